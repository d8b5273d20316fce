// Where the embedded default data (config/default/) is found.
#pragma once

#include <filesystem>

namespace kobito {

// $KOBITO_DATA if set, else the config/default folder of the source tree this was built from.
std::filesystem::path DefaultDataDir();

}  // namespace kobito
