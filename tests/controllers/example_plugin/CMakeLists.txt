# An out-of-tree controller plugin, built against the installed wheg package exactly as a
# lab would build its own (see docs/controllers.md): example_roll speaks the current ABI
# (with set_params); example_roll_v1 is the same source built as an ABI 1 plugin, as one
# compiled against the version 1 header, which the host must keep loading.
cmake_minimum_required(VERSION 3.16)
project(wheg_example_plugin LANGUAGES CXX)

find_package(wheg REQUIRED)

foreach(target example_roll example_roll_v1)
  add_library(${target} MODULE example_roll.cpp)
  target_link_libraries(${target} PRIVATE wheg::controller_api)
  set_target_properties(${target} PROPERTIES PREFIX "" CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                                             CXX_VISIBILITY_PRESET hidden)
endforeach()
target_compile_definitions(example_roll_v1 PRIVATE WHEG_PLUGIN_ABI_VERSION=1)
