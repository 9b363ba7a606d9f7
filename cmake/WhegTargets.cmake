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

# wheg_library(NAME SOURCES ... [DEPS ...] [PUBLIC_DEPS ...])
# A static library whose public headers live in <folder>/include.
function(wheg_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PUBLIC_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  add_library(wheg::${name} ALIAS ${name})
  target_include_directories(${name} PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_DEPS})
  wheg_target_defaults(${name})
endfunction()

# wheg_test(NAME SOURCES ... DEPS ... [LABELS ...] [SERIAL])
# SERIAL: ctest runs these tests alone (real-time processes that other tests would starve).
function(wheg_test name)
  cmake_parse_arguments(ARG "SERIAL" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE WHEG_ASSET_DIR="${WHEG_ASSET_DIR}"
                             WHEG_PLUGIN_DIR="${WHEG_PLUGIN_DIR}")
  wheg_target_defaults(${name})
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
