wheg_bench(controllers_bench SOURCES controllers_bench.cpp
           DEPS wheg::controller_host wheg::robot wheg::core)
