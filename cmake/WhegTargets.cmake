# Helpers that give every wheg target the same warnings and layout rules.

set(WHEG_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wnull-dereference)
if(WHEG_WERROR)
  list(APPEND WHEG_WARNINGS -Werror)
endif()

# `wheg_unit_tests` builds exactly what `ctest -L unit` runs (the asan preset builds only
# this). wheg_test adds its unit tests; a unit test added with add_test must add its
# executable with add_dependencies(wheg_unit_tests ...).
add_custom_target(wheg_unit_tests)

# With WHEG_WERROR our own targets get warnings as errors; third-party headers come in as
# SYSTEM includes through their imported targets, so their warnings never fail our build.
function(wheg_target_defaults target)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${WHEG_WARNINGS}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
endfunction()

# Precompiled headers (WHEG_PCH): nlohmann/json.hpp and the standard headers are most of
# the parse time of the JSON-reading files, gtest.h of every test. One PCH is built per
# kind of object and reused by every target of that kind, since a PCH is valid only with
# the flags it was built with: wheg_pch_lib for the static libraries that use JSON (-fPIC),
# wheg_pch_test for the tests (-fPIE, gtest). Code must still include what it uses, since
# a build with -DWHEG_PCH=OFF sees only its own includes.
option(WHEG_PCH "Precompile the standard, JSON and gtest headers" ON)
set(WHEG_PCH_HEADERS <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdio>
    <filesystem> <fstream> <functional> <map> <memory> <mutex> <optional> <sstream> <string>
    <string_view> <thread> <vector> <nlohmann/json.hpp>)
set(WHEG_CCACHE_SLOPPINESS pch_defines,time_macros,include_file_mtime,include_file_ctime)

# The same in every test and in their PCH (clang refuses a PCH whose macros differ).
function(_wheg_test_definitions target)
  target_compile_definitions(${target} PRIVATE WHEG_ASSET_DIR="${WHEG_ASSET_DIR}"
                             WHEG_PLUGIN_DIR="${WHEG_PLUGIN_DIR}")
endfunction()

function(_wheg_use_pch target owner)
  if(NOT WHEG_PCH)
    return()
  endif()
  if(NOT TARGET ${owner})
    set(source "${CMAKE_BINARY_DIR}/${owner}.cpp")
    if(owner STREQUAL "wheg_pch_test")
      file(CONFIGURE OUTPUT "${source}" CONTENT "int main() { return 0; }\n")
      add_executable(${owner} EXCLUDE_FROM_ALL "${source}")
      target_link_libraries(${owner} PRIVATE GTest::gtest nlohmann_json::nlohmann_json)
      _wheg_test_definitions(${owner})
      set(headers ${WHEG_PCH_HEADERS} <gtest/gtest.h>)
    else()
      file(CONFIGURE OUTPUT "${source}" CONTENT "namespace wheg {}\n")
      add_library(${owner} STATIC EXCLUDE_FROM_ALL "${source}")
      target_link_libraries(${owner} PRIVATE nlohmann_json::nlohmann_json)
      set(headers ${WHEG_PCH_HEADERS})
    endif()
    wheg_target_defaults(${owner})
    target_precompile_headers(${owner} PRIVATE ${headers})
    _wheg_ccache_pch(${owner})
  endif()
  target_precompile_headers(${target} REUSE_FROM ${owner})
  _wheg_ccache_pch(${target})
endfunction()

# ccache caches files that use a PCH only with these sloppiness settings (its manual,
# "Precompiled headers"); clang must also leave the build time out of the PCH.
function(_wheg_ccache_pch target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    target_compile_options(${target} PRIVATE "SHELL:-Xclang -fno-pch-timestamp")
  endif()
  if(CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache")
    set_property(TARGET ${target} PROPERTY CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
                 CCACHE_SLOPPINESS=${WHEG_CCACHE_SLOPPINESS} ${CMAKE_CXX_COMPILER_LAUNCHER})
  endif()
endfunction()

# wheg_library(NAME SOURCES ... [DEPS ...] [PUBLIC_DEPS ...])
# A static library whose public headers live in <folder>/include.
function(wheg_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PUBLIC_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  add_library(wheg::${name} ALIAS ${name})
  target_include_directories(${name} PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_DEPS})
  wheg_target_defaults(${name})
  # Only the JSON users: the others parse little, and some (cpg) change visibility flags.
  if("nlohmann_json::nlohmann_json" IN_LIST ARG_DEPS
     OR "nlohmann_json::nlohmann_json" IN_LIST ARG_PUBLIC_DEPS)
    _wheg_use_pch(${name} wheg_pch_lib)
  endif()
endfunction()

# wheg_test(NAME SOURCES ... DEPS ... [LABELS ...] [SERIAL])
# SERIAL: ctest runs these tests alone (real-time processes that other tests would starve).
function(wheg_test name)
  cmake_parse_arguments(ARG "SERIAL" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest_main)
  _wheg_test_definitions(${name})
  wheg_target_defaults(${name})
  _wheg_use_pch(${name} wheg_pch_test)
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if("unit" IN_LIST ARG_LABELS)
    add_dependencies(wheg_unit_tests ${name})
  endif()
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" RUN_SERIAL ${serial}
                       DISCOVERY_TIMEOUT 60)
endfunction()
