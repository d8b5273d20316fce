#include "kobito/propdrive/transport.hpp"

#include <fmt/format.h>

namespace kobito::propdrive {

std::string Describe(const PropDeviceInfo& d) {
  return fmt::format("{:04x}:{:04x}{} at {}", d.vid, d.pid,
                     d.serial.empty() ? "" : fmt::format(" serial {}", d.serial), d.port);
}

}  // namespace kobito::propdrive
