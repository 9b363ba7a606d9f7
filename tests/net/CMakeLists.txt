find_package(Boost 1.74 REQUIRED)

# The fake session (a test double of the engine's) and the Beast client are shared by the
# integration tests and the benchmarks.
add_library(net_test_support STATIC fake_session.cpp ws_client.cpp)
target_include_directories(net_test_support PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(net_test_support PUBLIC wheg::core nlohmann_json::nlohmann_json
                      PRIVATE Boost::headers Threads::Threads)
wheg_target_defaults(net_test_support)
# See net/CMakeLists.txt: GCC's -Wtsan about Asio's fences.
set_source_files_properties(ws_client.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-Wno-tsan>")

wheg_test(net_unit_tests
  SOURCES protocol_test.cpp static_files_test.cpp session_helpers_test.cpp dispatcher_test.cpp
          limits_test.cpp token_test.cpp client_slots_test.cpp send_queue_test.cpp
  DEPS wheg::net net_test_support nlohmann_json::nlohmann_json
  LABELS unit)

wheg_test(net_integration_tests
  SOURCES server_test.cpp
  DEPS wheg::net net_test_support Threads::Threads
  LABELS integration)

# The fuzz target lives in tests/fuzz; tests/CMakeLists.txt does not list that folder (yet).
add_subdirectory("${CMAKE_CURRENT_SOURCE_DIR}/../fuzz" "${CMAKE_CURRENT_BINARY_DIR}/../fuzz")

# The JSON Schemas of net/schema/ against the docs' examples and real traffic (needs Python 3
# with jsonschema >= 4.18, Debian's python3-jsonschema; skipped when missing).
add_executable(net_schema_samples schema_samples.cpp)
target_link_libraries(net_schema_samples PRIVATE wheg::net net_test_support)
wheg_target_defaults(net_schema_samples)
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import jsonschema, referencing"
                  RESULT_VARIABLE schema_modules_missing OUTPUT_QUIET ERROR_QUIET)
  if(NOT schema_modules_missing)
    add_test(NAME net_schema_check
             COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/check_schemas.py"
                     "${PROJECT_SOURCE_DIR}/net/schema" "${PROJECT_SOURCE_DIR}/docs/api.md"
                     $<TARGET_FILE:net_schema_samples>)
    set_tests_properties(net_schema_check PROPERTIES LABELS unit)
    add_dependencies(wheg_unit_tests net_schema_samples)
  else()
    message(STATUS "net: python3 jsonschema missing, net_schema_check skipped")
  endif()
endif()
