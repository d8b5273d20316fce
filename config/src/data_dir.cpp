#include "kobito/config/data_dir.hpp"

#include <cstdlib>

namespace kobito {

std::filesystem::path DefaultDataDir() {
  if (const char* env = std::getenv("KOBITO_DATA"); env && *env) return env;
  return KOBITO_DEFAULT_DATA_DIR;
}

}  // namespace kobito
