find_package(benchmark REQUIRED)

# wheg_bench(NAME SOURCES ... DEPS ...): a Google Benchmark binary; run by hand or by
# bench/run-all, never as a pass/fail test.
function(wheg_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE WHEG_ASSET_DIR="${WHEG_ASSET_DIR}"
                             WHEG_PLUGIN_DIR="${WHEG_PLUGIN_DIR}")
  wheg_target_defaults(${name})
endfunction()

foreach(folder core robot controllers engine hardware net)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt")
    add_subdirectory(${folder})
  endif()
endforeach()
