# Fuzz targets for the network layer's parsers (design habit 7: a fuzz target per parser):
#   fuzz_protocol     wheg.v1 client messages (net/src/protocol_parse.cpp)
#   fuzz_static_path  HTTP request targets -> files under the web root
# With clang each is a libFuzzer binary (-fsanitize=fuzzer plus ASan and UBSan); with GCC it
# links standalone_driver.cpp, which replays the seed corpus and mutates it at random. Either
# way `ctest -L fuzz` runs each for WHEG_FUZZ_SECONDS. The sources under test are compiled
# into the targets so that libFuzzer instruments them.
set(WHEG_FUZZ_SECONDS 5 CACHE STRING "How long each fuzz test runs under ctest")

function(wheg_fuzz name)
  cmake_parse_arguments(ARG "" "CORPUS;DICT" "SOURCES" ${ARGN})
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(${name} ${ARG_SOURCES})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(${name} ${ARG_SOURCES} standalone_driver.cpp)
  endif()
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/net/include"
                                             "${PROJECT_SOURCE_DIR}/net/src")
  target_link_libraries(${name} PRIVATE wheg::core nlohmann_json::nlohmann_json)
  wheg_target_defaults(${name})

  # libFuzzer adds what it finds to the first folder: a scratch folder in the build tree.
  set(work "${CMAKE_CURRENT_BINARY_DIR}/${name}.work")
  file(MAKE_DIRECTORY "${work}/corpus")
  set(dict_flag "")
  if(ARG_DICT)
    set(dict_flag "-dict=${ARG_DICT}")
  endif()
  add_test(NAME net_${name}
           COMMAND ${name} -max_total_time=${WHEG_FUZZ_SECONDS} -seed=1 ${dict_flag}
                   "-artifact_prefix=${work}/" "${work}/corpus" "${ARG_CORPUS}"
           WORKING_DIRECTORY "${work}")
  math(EXPR timeout "${WHEG_FUZZ_SECONDS} * 4 + 60")
  set_tests_properties(net_${name} PROPERTIES LABELS "unit;fuzz" TIMEOUT ${timeout})
  add_dependencies(wheg_unit_tests ${name})
endfunction()

wheg_fuzz(fuzz_protocol
  SOURCES protocol_fuzz.cpp "${PROJECT_SOURCE_DIR}/net/src/protocol_parse.cpp"
          "${PROJECT_SOURCE_DIR}/net/src/protocol_encode.cpp"
  CORPUS "${CMAKE_CURRENT_SOURCE_DIR}/corpus/protocol"
  DICT "${CMAKE_CURRENT_SOURCE_DIR}/protocol.dict")
wheg_fuzz(fuzz_static_path
  SOURCES static_path_fuzz.cpp "${PROJECT_SOURCE_DIR}/net/src/static_files.cpp"
          "${PROJECT_SOURCE_DIR}/net/src/protocol_encode.cpp"
  CORPUS "${CMAKE_CURRENT_SOURCE_DIR}/corpus/static_path")
