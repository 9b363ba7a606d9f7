# One tick of the hardware loop (memory bus and pty), and the 50 Hz stream's period jitter
# over a pty (a plain program: it runs for seconds on the real clock and prints percentiles).
wheg_bench(hardware_bench SOURCES hardware_tick_bench.cpp DEPS wheg::hardware Threads::Threads)

add_executable(hardware_jitter hardware_jitter.cpp)
target_link_libraries(hardware_jitter PRIVATE wheg::hardware Threads::Threads)
wheg_target_defaults(hardware_jitter)
