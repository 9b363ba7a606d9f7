# HTTP static files and the wheg.v1 websocket API. Beast is header-only and heavy: it is
# included (through src/beast.hpp) by the socket side alone (the server, the listener, the
# sessions, the pump); the protocol files use nlohmann-json only.
find_package(Boost 1.74 REQUIRED)

wheg_library(net
  SOURCES src/protocol_parse.cpp src/protocol_encode.cpp src/dispatcher.cpp
          src/static_files.cpp src/request_guard.cpp src/http_limits.cpp
          src/slow_requests.cpp src/client_slots.cpp src/token.cpp src/send_queue.cpp
          src/tick_frames.cpp src/shared_state.cpp src/listener.cpp src/http_session.cpp
          src/websocket_session.cpp src/telemetry_pump.cpp src/server.cpp
  PUBLIC_DEPS wheg::core
  DEPS Boost::headers nlohmann_json::nlohmann_json Threads::Threads)

# Under ThreadSanitizer GCC 12 warns (-Wtsan) that Asio's std::atomic_thread_fence is not
# instrumented; the warning is about Asio's code, reported in a libstdc++ header.
set_source_files_properties(
  src/server.cpp src/listener.cpp src/http_session.cpp
  src/websocket_session.cpp src/telemetry_pump.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-Wno-tsan>")
