// The force experiment's file (config/default/experiment.toml, docs/character-ai.md "The force
// experiment"): the grid of forces, when a run has come to rest, the classifier's thresholds, the
// observer's training set and the contact sheets. Every value is the file's.
#pragma once

#include <filesystem>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <vector>

#include "kobito/config/error.hpp"

namespace kobito {

struct ExperimentDef {
  double settle_s = 0;                                   // [subject]
  std::vector<double> heights, lateral, directions_deg;  // [grid]
  double weak_n_s = 0, strong_n_s = 0, duration_s = 0;
  std::vector<double> intervals_s, second_directions_deg;  // [double]
  std::vector<bool> second_strong;
  double rest_speed_m_s = 0, rest_rate_rad_s = 0, rest_for_s = 0, timeout_s = 0;  // [rest]
  double lying_deg = 0, travel_min_m = 0, turn_min_deg = 0;                       // [classifier]
  std::vector<int> observed_heights, observed_lateral, observed_directions;       // [observer]
  struct Sheet {
    double frame_every_s = 0;
    int max_frames = 0, columns = 0;
    glm::ivec2 thumb_px{0};
    glm::dvec3 camera_m{0.0}, looks_at_m{0.0};
    double fov_deg = 0;

    bool operator==(const Sheet&) const = default;
  } sheet;

  bool operator==(const ExperimentDef&) const = default;
};

// The embedded default: experiment.toml of DefaultDataDir().
std::filesystem::path DefaultExperimentFile();

// Reads `file` over DefaultExperimentFile() (a field the file leaves out is the default file's);
// errors name file:line and field; indices of [observer] checked against [grid].
Result<ExperimentDef> LoadExperimentDef(const std::filesystem::path& file);

}  // namespace kobito
