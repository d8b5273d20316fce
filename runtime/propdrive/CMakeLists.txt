# The prop drive (docs/prop-drive.md, docs/prop-drive-protocol.md): protocol, safety limiter,
# host driver over libusb-1.0, and the simulated device. Public headers:
# runtime/include/kobito/runtime/prop_drive*.hpp; libusb stays inside libusb_transport.cpp.
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)

add_library(kobito_propdrive STATIC
  protocol.cpp
  limits.cpp
  settings.cpp
  drive.cpp
  sim_device.cpp
  sim_bus.cpp
  libusb_transport.cpp)
add_library(kobito::propdrive ALIAS kobito_propdrive)
target_include_directories(kobito_propdrive PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(kobito_propdrive
  PUBLIC kobito::config Threads::Threads
  PRIVATE PkgConfig::LIBUSB fmt::fmt)
# The simulated device is stepped by the demo's simulation: same rule as sim/ and animation/.
target_compile_options(kobito_propdrive PRIVATE -ffp-contract=off)
