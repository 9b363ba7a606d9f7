cmake_minimum_required(VERSION 3.25)
project(wheg VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Simulator, server and hardware bridge for CPG-driven transformable wheel-legged robots")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(WHEG_BUILD_TESTS "Build the tests" ON)
option(WHEG_BUILD_BENCH "Build the benchmarks" ON)
# OFF for a plain configure, so that a newer compiler's new warning does not stop a user's
# build; ON in every preset and in CI.
option(WHEG_WERROR "Treat warnings in wheg's own targets as errors" OFF)

include(GNUInstallDirs)
include(cmake/WhegTargets.cmake)

# Plugins land here so that the host finds them without installing anything.
set(WHEG_PLUGIN_DIR "${CMAKE_BINARY_DIR}/plugins")
# Source-tree assets (robots, scenes, scenarios) are found relative to this folder.
set(WHEG_ASSET_DIR "${CMAKE_SOURCE_DIR}/assets")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

# Folders in dependency order (see docs/architecture.md); each exists only once it has code.
foreach(folder core robot controllers engine hardware net app)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt")
    add_subdirectory(${folder})
  endif()
endforeach()

if(WHEG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WHEG_BUILD_BENCH AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
