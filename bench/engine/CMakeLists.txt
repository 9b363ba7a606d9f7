wheg_bench(engine_bench SOURCES engine_bench.cpp DEPS wheg::engine Threads::Threads)
