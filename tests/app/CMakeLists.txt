# The `wheg` binary end to end: `wheg serve --backend odrive` against `wheg odrive-emu --sim`
# as real child processes over pseudo-terminals, driven through the websocket API.
if(TARGET wheg AND TARGET net_test_support)
  wheg_test(app_serve_odrive_tests
    SOURCES serve_odrive_test.cpp child_process.cpp pty_relay.cpp
    DEPS wheg::hardware net_test_support nlohmann_json::nlohmann_json Threads::Threads
    LABELS integration
    SERIAL)
  target_compile_definitions(app_serve_odrive_tests PRIVATE WHEG_BINARY="$<TARGET_FILE:wheg>")
  add_dependencies(app_serve_odrive_tests wheg)
endif()

# The emulator's axes driving the physics world of `odrive-emu --sim` in every control mode.
if(TARGET wheg AND TARGET engine AND TARGET hardware)
  wheg_test(app_emu_world_tests
    SOURCES emu_world_test.cpp "${PROJECT_SOURCE_DIR}/app/emu_world.cpp"
    DEPS wheg::hardware wheg::engine
    LABELS unit)
  target_include_directories(app_emu_world_tests PRIVATE "${PROJECT_SOURCE_DIR}/app")
endif()
