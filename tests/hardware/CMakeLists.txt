# Unit tests: codec, SLCAN, buses, emulator, and the backend against the emulator over the
# in-memory bus on a ManualClock (deterministic). Integration: the same backend over a real
# pseudo-terminal with the emulator in a thread, on the real clock.
wheg_test(hardware_tests
  SOURCES bus_test.cpp cansimple_test.cpp cansimple_spec_test.cpp slcan_test.cpp emulator_test.cpp
          emulator_wire_test.cpp
          hardware_backend_test.cpp
  DEPS wheg::hardware Threads::Threads
  LABELS unit)
wheg_test(hardware_pty_tests
  SOURCES hardware_backend_pty_test.cpp
  DEPS wheg::hardware Threads::Threads
  LABELS integration)

# Fuzz target for the SLCAN parser and the CANSimple decoder: libFuzzer with clang, a seeded
# random driver with GCC; `ctest -L fuzz` runs it for WHEG_HARDWARE_FUZZ_SECONDS.
set(WHEG_HARDWARE_FUZZ_SECONDS 3 CACHE STRING "How long the hardware fuzz test runs under ctest")
add_executable(hardware_fuzz hardware_fuzz.cpp)
target_link_libraries(hardware_fuzz PRIVATE wheg::hardware)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_definitions(hardware_fuzz PRIVATE WHEG_LIBFUZZER)
  target_compile_options(hardware_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(hardware_fuzz PRIVATE -fsanitize=fuzzer)
endif()
wheg_target_defaults(hardware_fuzz)
add_test(NAME hardware_fuzz_slcan_cansimple
         COMMAND hardware_fuzz -max_total_time=${WHEG_HARDWARE_FUZZ_SECONDS} -seed=1)
set_tests_properties(hardware_fuzz_slcan_cansimple PROPERTIES LABELS "unit;fuzz"
                     TIMEOUT 120)
add_dependencies(wheg_unit_tests hardware_fuzz)
