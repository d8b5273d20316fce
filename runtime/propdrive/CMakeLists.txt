# The prop drive (docs/prop-drive-protocol.md): the wire protocol. Public headers:
# runtime/include/kobito/runtime/prop_drive*.hpp.
find_package(fmt REQUIRED)

add_library(kobito_propdrive STATIC
  protocol.cpp)
add_library(kobito::propdrive ALIAS kobito_propdrive)
target_include_directories(kobito_propdrive PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(kobito_propdrive
  PUBLIC kobito::config
  PRIVATE fmt::fmt)
