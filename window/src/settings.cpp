#include "kobito/window/settings.hpp"

namespace kobito::runtime {

Result<WindowSettings> LoadWindowSettings(const std::filesystem::path& file) {
  auto def = LoadWindowDef(file);
  if (!def) return std::unexpected(def.error());
  return WindowSettings{*def, DisplayMapping{}};
}

}  // namespace kobito::runtime
