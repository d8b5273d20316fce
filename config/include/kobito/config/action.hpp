// The character actions: what the AI chooses (sim/), what the animation shows for it (a keyframe
// set per action, keyframes/<character>.toml [actions]) and what the state log writes ("action",
// shared/DESIGN.md). One enum, one list of names; a new action is added here first.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace kobito {

enum class Action { kIdle, kTurnLeft, kTurnRight, kWalk, kRun, kPush, kStandup };

// Every action in enum order, as the state log and the keyframe files name them.
inline constexpr std::array<std::string_view, 7> kActionNames = {
    "idle", "turn_left", "turn_right", "walk", "run", "push", "standup"};
inline constexpr std::size_t kActionCount = kActionNames.size();
// kStandup is the last enumerator: an action added after it moves this check.
static_assert(kActionCount == static_cast<std::size_t>(Action::kStandup) + 1);

constexpr std::string_view ActionName(Action a) {
  return kActionNames[static_cast<std::size_t>(a)];
}

// The action named `name`, or nothing for a name that is not one of kActionNames.
constexpr std::optional<Action> ParseAction(std::string_view name) {
  for (std::size_t i = 0; i < kActionCount; ++i)
    if (kActionNames[i] == name) return static_cast<Action>(i);
  return std::nullopt;
}

}  // namespace kobito
