# Benchmarks of the real-time layer. valved_add_bench() is defined in bench/CMakeLists.txt.
# bench_rt_latency runs the real control core on the rt thread, fed by a lock-step trial of the
# simulator recorded beforehand (valved::lockstep: config, loaders, the driver shell, sim mapping).
valved_add_bench(NAME bench_rt_latency SOURCES rt_latency_bench.cpp trial_recording.cpp
                 LIBS valved::lockstep valved::scene_loader valved::rt Eigen3::Eigen Threads::Threads)
# bench_core_ticks: the same replay on the calling thread, for callgrind (bench/rt/core-tick-instructions);
# not in the bench list: its figure needs valgrind.
add_executable(bench_core_ticks core_tick_profile.cpp trial_recording.cpp)
target_link_libraries(bench_core_ticks PRIVATE valved::lockstep valved::scene_loader valved::rt Eigen3::Eigen Threads::Threads)
target_compile_definitions(bench_core_ticks PRIVATE VALVED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
