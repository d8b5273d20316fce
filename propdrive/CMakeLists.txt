# The prop drive (docs/prop-drive.md, docs/prop-drive-protocol.md): protocol, safety limiter,
# host driver over libusb-1.0, and the simulated device. Public headers in
# include/kobito/propdrive/; libusb stays inside src/libusb_transport.cpp.
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)

# The simulated device is stepped by the demo's simulation: same rule as sim/ and animation/.
kobito_module(propdrive DETERMINISTIC SOURCES
  src/protocol.cpp
  src/limits.cpp
  src/transport.cpp
  src/drive.cpp
  src/sim_device.cpp
  src/sim_bus.cpp
  src/libusb_transport.cpp)
target_link_libraries(kobito_propdrive
  PUBLIC kobito::config Threads::Threads
  PRIVATE PkgConfig::LIBUSB fmt::fmt)
