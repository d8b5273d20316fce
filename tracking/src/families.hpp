// apriltag families by name (internal: apriltag types stay out of public headers).
#pragma once

#include <memory>
#include <string_view>

extern "C" {  // the common/ headers apriltag.h pulls in have no C++ guards
#include <apriltag/apriltag.h>
}

namespace kobito::tracking {

struct FamilyDeleter {
  void (*destroy)(apriltag_family_t*) = nullptr;
  void operator()(apriltag_family_t* f) const { destroy(f); }
};
using FamilyPtr = std::unique_ptr<apriltag_family_t, FamilyDeleter>;

// The family called `name` ("tag36h11", ...), or null for an unknown name.
FamilyPtr CreateFamily(std::string_view name);

}  // namespace kobito::tracking
