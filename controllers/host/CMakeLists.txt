# Loads controller plugins and runs them behind wheg::Controller.
wheg_library(controller_host
  SOURCES src/plugin_library.cpp src/plugin_controller.cpp
  PUBLIC_DEPS wheg::core wheg::robot
  DEPS controller_api ${CMAKE_DL_LIBS})
