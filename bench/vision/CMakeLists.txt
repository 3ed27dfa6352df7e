# Benchmarks of vision. valved_add_bench() is defined in bench/CMakeLists.txt.
