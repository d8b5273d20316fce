#include "kobito/window/settings.hpp"

namespace kobito::window {

Result<WindowSettings> LoadWindowSettings(const std::filesystem::path& file) {
  auto def = LoadWindowDef(file);
  if (!def) return std::unexpected(def.error());
  return WindowSettings{*def, DisplayMapping{}};
}

}  // namespace kobito::window
