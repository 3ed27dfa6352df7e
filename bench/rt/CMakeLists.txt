# Benchmarks of the real-time layer. valved_add_bench() is defined in bench/CMakeLists.txt.
# bench_rt_latency runs the real control core on the rt thread, fed by a lock-step trial of the
# simulator recorded beforehand (valved::daemon: config, loaders, vision pipelines, sim mapping).
valved_add_bench(NAME bench_rt_latency SOURCES rt_latency_bench.cpp trial_recording.cpp
                 LIBS valved::daemon valved::rt Eigen3::Eigen Threads::Threads)
