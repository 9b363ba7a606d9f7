wheg_library(core
  SOURCES src/control_loop.cpp src/session.cpp
  PUBLIC_DEPS Eigen3::Eigen)
