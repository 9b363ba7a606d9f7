wheg_library(core
  SOURCES src/control_loop.cpp
  PUBLIC_DEPS Eigen3::Eigen)
