cmake_minimum_required(VERSION 3.25)
project(kobito VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(KOBITO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(KOBITO_BUILD_TESTS "Build the test suites and benchmarks" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(KOBITO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
include(cmake/KobitoModule.cmake)

# Default data (config/default) is found at run time through this path unless KOBITO_DATA is set.
set(KOBITO_DEFAULT_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/config/default")

add_subdirectory(config)
add_subdirectory(animation)
add_subdirectory(tracking)
add_subdirectory(sim)
add_subdirectory(calibration)
add_subdirectory(propdrive)
add_subdirectory(window)
add_subdirectory(runtime)

if(KOBITO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
