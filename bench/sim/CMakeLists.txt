# Benchmarks of the simulator. valved_add_bench() is defined in bench/CMakeLists.txt.
valved_add_bench(NAME sim_bench SOURCES sim_bench.cpp LIBS valved::sim valved::config valved::scene_loader)
