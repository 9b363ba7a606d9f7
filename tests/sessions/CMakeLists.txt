# One conformance suite for every session: the SessionRunner over the simulation's and over
# the robot's SessionBackend (the robot: the ODrive emulator over a real SLCAN
# pseudo-terminal). Real time, a few seconds per case.
wheg_test(session_conformance_tests
  SOURCES conformance_test.cpp
  DEPS wheg::engine wheg::hardware Threads::Threads
  LABELS integration)
