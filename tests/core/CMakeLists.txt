wheg_test(core_tests SOURCES control_loop_test.cpp expected_test.cpp loop_tasks_test.cpp
  rotation_test.cpp session_recording_test.cpp session_runner_test.cpp tick_timing_test.cpp
  DEPS wheg::core Threads::Threads)
