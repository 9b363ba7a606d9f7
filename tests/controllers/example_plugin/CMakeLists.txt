# An out-of-tree controller plugin, built against the installed wheg package exactly as a
# lab would build its own (see docs/controllers.md).
cmake_minimum_required(VERSION 3.16)
project(wheg_example_plugin LANGUAGES CXX)

find_package(wheg REQUIRED)

add_library(example_roll MODULE example_roll.cpp)
target_link_libraries(example_roll PRIVATE wheg::controller_api)
set_target_properties(example_roll PROPERTIES PREFIX "" CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                                              CXX_VISIBILITY_PRESET hidden)
