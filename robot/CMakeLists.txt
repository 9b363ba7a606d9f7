# The default robot is compiled in, so `wheg` works from any folder with no assets at hand.
set(default_robot_json "${WHEG_ASSET_DIR}/robots/wheg5-paper.json")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${default_robot_json}")
file(READ "${default_robot_json}" WHEG_DEFAULT_ROBOT_JSON)
configure_file(src/default_robot.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/default_robot.cpp" @ONLY)

file(GLOB robot_sources CONFIGURE_DEPENDS src/*.cpp)
wheg_library(robot
  SOURCES ${robot_sources} "${CMAKE_CURRENT_BINARY_DIR}/default_robot.cpp"
  PUBLIC_DEPS wheg::core nlohmann_json::nlohmann_json)
