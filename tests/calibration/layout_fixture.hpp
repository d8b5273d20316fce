// Shared by the layout calibration tests: the default settings, perturbed layouts, layout
// comparison.
#pragma once

#include <gtest/gtest.h>

#include <glm/gtx/quaternion.hpp>

#include "../tracking/fixture.hpp"
#include "kobito/calibration/layout_calibration.hpp"
#include "kobito/tracking/projection.hpp"

namespace kobito::calibration {

// The default layout.toml.
inline LayoutCalibrationDef DefaultLayoutDef() {
  auto def = LoadLayoutCalibrationDef(DefaultLayoutCalibrationFile());
  EXPECT_TRUE(def) << def.error().message();
  return def.value_or(LayoutCalibrationDef{});
}

inline LayoutSolverSettings Settings() { return DefaultLayoutDef().solver; }

// `layout` with every tag but `keep` moved in its plane by up to 3 mm, off it by up to 0.5 mm,
// turned about its normal by up to 2 deg and tilted by up to 0.6 deg, differently for each tag.
inline TagLayout Perturbed(TagLayout layout, int keep) {
  for (size_t i = 0; i < layout.tags.size(); ++i) {
    TagPlacement& t = layout.tags[i];
    if (t.id == keep) continue;
    const double s = double(i) + 1;
    const glm::dvec3 shift_tag(3e-3 * std::sin(1.7 * s), 3e-3 * std::cos(2.3 * s),
                               5e-4 * std::sin(0.9 * s));
    t.T_object_tag.p += t.T_object_tag.q * shift_tag;
    const glm::dquat turn =
        glm::angleAxis(glm::radians(2.0 * std::cos(1.1 * s)), glm::dvec3(0, 0, 1)) *
        glm::angleAxis(glm::radians(0.6), glm::normalize(glm::dvec3(std::sin(s), std::cos(s), 0)));
    t.T_object_tag.q = glm::normalize(t.T_object_tag.q * turn);
  }
  return layout;
}

// The largest position and rotation difference of a tag between two layouts.
struct Worst {
  double mm = 0, deg = 0;
};

inline Worst Compare(const TagLayout& measured, const TagLayout& truth) {
  Worst w;
  for (const TagPlacement& t : measured.tags) {
    const TagPlacement* u = truth.Find(t.id);
    EXPECT_NE(u, nullptr) << t.id;
    w.mm = std::max(w.mm, 1000 * glm::length(t.T_object_tag.p - u->T_object_tag.p));
    w.deg =
        std::max(w.deg, glm::degrees(tracking::AngleBetween(t.T_object_tag.q, u->T_object_tag.q)));
  }
  return w;
}

}  // namespace kobito::calibration
