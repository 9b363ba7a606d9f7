file(GLOB robot_test_sources CONFIGURE_DEPENDS *_test.cpp)
wheg_test(robot_tests SOURCES ${robot_test_sources} DEPS wheg::robot)
