// The paper's force experiment (shared/METHOD.md 5.1-5.2; docs/character-ai.md "The force
// experiment"): the grid of forces (config/default/experiment.toml:
// kobito/config/experiment_def.hpp), one run of a pushed Kobito until it rests again, the
// rule-based motion-pattern classifier over a run's state log, and the nearest-neighbour observer
// that guesses the force back from the motion. No GL, no clock: deterministic for a given binary,
// data and seed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "kobito/config/error.hpp"
#include "kobito/config/experiment_def.hpp"
#include "kobito/runtime/kobito_poses.hpp"
#include "kobito/runtime/sim_data.hpp"
#include "kobito/sim/world.hpp"

namespace kobito::runtime {

// One force: indices into the grid's heights and lateral offsets, a direction and a strength.
struct Force {
  int height = 0, lateral = 0;
  double direction_deg = 0.0;
  bool strong = false;
};

struct Condition {
  std::string id;  // "s-h1-l2-d090-weak", "d-...": unique, used for file names
  Force first;
  std::optional<Force> second;
  double interval_s = 0.0;  // second force this long after the first
};

// A force's part of a condition id, e.g. "h1-l2-d090-weak"; a single force's id is "s-" + it.
std::string ForceId(const Force& force);

// Every single force (heights x lateral x directions x strengths), then, with `doubles`, the
// double forces of [double]; in a fixed order.
std::vector<Condition> ExperimentGrid(const ExperimentDef& def, bool doubles);

// The push `force` makes on `character` standing at the origin facing +z: the impulse along the
// direction through the body's surface at the force's height and lateral offset.
sim::KobitoPush PushOf(const ExperimentDef& def, const CharacterDef& character, const Force& force);

// One tick as the state log records it (Kobito 0).
struct Sample {
  double t_s = 0.0;
  glm::dvec3 p_m{0.0};
  glm::dquat q{1, 0, 0, 0};
  glm::dvec3 v_m_s{0.0}, w_rad_s{0.0};
  std::string posture;
};

// The state log of one run: header and tick lines, and when the first force came.
struct RunLog {
  std::vector<std::string> lines;
  double first_force_s = 0.0;
  bool rested = false;  // false: timed out
};

// Called after every tick with the world and the poses (for drawing); may be empty.
using TickObserver = std::function<void(const sim::World&, const KobitoPoses&)>;

// Runs `condition` on an upright, still Kobito (jittered by `seed`, 0: exactly as written) until
// it rests again or times out.
Result<RunLog> RunCondition(const SimData& data, const ExperimentDef& def,
                            const Condition& condition, std::uint64_t seed,
                            const TickObserver& observe = {});

// Kobito 0's samples of a state log whose first force came at first_force_s (the experiment's
// settle_s); the error names the file and line.
struct Trajectory {
  double first_force_s = 0.0;
  std::vector<Sample> samples;
};
Result<Trajectory> ReadTrajectory(const std::filesystem::path& state_log, double first_force_s);

// What the classifier reads off a run (docs/character-ai.md "Motion patterns").
struct MotionFeatures {
  std::string outcome;    // "stood", "stumbled", "fell-forward", "fell-backward", "fell-side"
  bool stumbled = false;  // balanced before it fell
  std::string travel;     // where the feet ended: "in-place", "forward", "forward-left", ...
  std::string direction;  // the pattern's direction: a fall's, where the head went as it lay
                          // down; a stumble's, its travel (8 sectors of the start heading)
  std::string turn;       // "none", "left", "right": a fall's by the time it lay down
  std::string postures;   // e.g. "normal>balance>settle>standup>normal"
  double travel_m = 0.0, turn_deg = 0.0, max_pitch_deg = 0.0, max_roll_deg = 0.0;
  double rest_s = 0.0;  // from the first force to the end of the run
};
MotionFeatures Classify(const ExperimentDef& def, const Trajectory& run);
// The pattern's name: what it did, which way and whether it turned, e.g. "stumbles, then falls
// back-left, turning right" or "sways".
std::string PatternOf(const MotionFeatures& f);

// The observer's view of a run: a fixed-length vector read off the state log alone (positions,
// tilts and heading at fixed times after the first force, in the start heading's frame).
std::vector<double> ObserverFeatures(const Trajectory& run);

}  // namespace kobito::runtime
