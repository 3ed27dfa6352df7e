# Benchmarks of the simulator. valved_add_bench() is defined in bench/CMakeLists.txt.
