wheg_library(core
  SOURCES src/control_loop.cpp src/controller_params.cpp src/loop_tasks.cpp src/recorder.cpp src/session.cpp src/session_runner.cpp
          src/session_recording.cpp src/tick_timing.cpp
  PUBLIC_DEPS Eigen3::Eigen)
