wheg_bench(robot_bench SOURCES kinematics_bench.cpp DEPS wheg::robot)
