# Engine tests: fast ones are `unit`, whole-run physics `integration`, long sweeps `slow`.
wheg_test(engine_unit_tests
  SOURCES scene_test.cpp terrain_test.cpp actuator_test.cpp geometry_test.cpp
  DEPS wheg::engine
  LABELS unit)
wheg_test(engine_physics_tests
  SOURCES drive_test.cpp determinism_test.cpp blowup_test.cpp obstacles_test.cpp
    suspension_test.cpp
  DEPS wheg::engine Threads::Threads
  LABELS integration)
wheg_test(engine_parity_tests
  SOURCES parity_test.cpp
  DEPS wheg::engine
  LABELS integration)
