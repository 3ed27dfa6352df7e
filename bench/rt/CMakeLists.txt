# Benchmarks of the real-time layer. valved_add_bench() is defined in bench/CMakeLists.txt.
valved_add_bench(NAME bench_rt_latency SOURCES rt_latency_bench.cpp LIBS valved::rt Eigen3::Eigen Threads::Threads)
