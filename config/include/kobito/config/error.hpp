// Error: what failed and where, returned through std::expected by anything that can fail
// because of its input (files, devices, solves). See shared/DESIGN.md, "Errors".
#pragma once

#include <expected>
#include <string>

namespace kobito {

struct Error {
  std::string where;  // file:line, field path, device path or tag id; may be empty
  std::string what;   // what is wrong, in words a user can act on

  // "where: what", or just "what" when where is empty.
  std::string message() const { return where.empty() ? what : where + ": " + what; }
};

template <class T>
using Result = std::expected<T, Error>;

inline std::unexpected<Error> Fail(std::string where, std::string what) {
  return std::unexpected<Error>(Error{std::move(where), std::move(what)});
}

}  // namespace kobito
