valved_add_bench(NAME bench_dds_robot SOURCES bench_dds_robot.cpp LIBS valved::backend_dds_robot valved::backend_sim
                                                                    valved::scene_loader valved::rt)
