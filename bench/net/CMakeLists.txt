# Network benchmarks (run by hand or by bench/run-all; figures in the issue note):
#   net_encode_bench   encoding one state frame (target < 20 us) and parsing requests
#   net_latency_bench  drive command to session with 20 clients subscribed at 30 Hz
#                      (target p99 < 20 ms, one 50 Hz tick)
#   net_soak_bench     clients coming and going; memory must stay flat (WHEG_SOAK_S, 60 s)
#   net_hostile_bench  issue 16: the holder under a watchers' flood, 256 trickling sockets
if(NOT TARGET net_test_support)
  find_package(Boost 1.74 REQUIRED)
  add_library(net_test_support STATIC "${PROJECT_SOURCE_DIR}/tests/net/fake_session.cpp"
                                      "${PROJECT_SOURCE_DIR}/tests/net/ws_client.cpp")
  target_include_directories(net_test_support PUBLIC "${PROJECT_SOURCE_DIR}/tests/net")
  target_link_libraries(net_test_support PUBLIC wheg::core nlohmann_json::nlohmann_json
                        PRIVATE Boost::headers Threads::Threads)
  wheg_target_defaults(net_test_support)
  set_source_files_properties("${PROJECT_SOURCE_DIR}/tests/net/ws_client.cpp" PROPERTIES
    COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-Wno-tsan>")
endif()

wheg_bench(net_encode_bench SOURCES encode_bench.cpp DEPS wheg::net)
wheg_bench(net_latency_bench SOURCES latency_bench.cpp DEPS wheg::net net_test_support)
wheg_bench(net_soak_bench SOURCES soak_bench.cpp DEPS wheg::net net_test_support)

# Issue 16's figures against the real `wheg serve` as a child process:
#   net_hostile_bench  the holder's reply latency while 60 watchers flood slow requests;
#                      the server's RSS and tick jitter while 256 sockets trickle heads
if(TARGET wheg)
  wheg_bench(net_hostile_bench
    SOURCES hostile_load_bench.cpp "${PROJECT_SOURCE_DIR}/tests/app/child_process.cpp"
    DEPS net_test_support nlohmann_json::nlohmann_json Threads::Threads)
  target_include_directories(net_hostile_bench PRIVATE "${PROJECT_SOURCE_DIR}/tests/app")
  target_compile_definitions(net_hostile_bench PRIVATE WHEG_BINARY="$<TARGET_FILE:wheg>")
  add_dependencies(net_hostile_bench wheg)
endif()
