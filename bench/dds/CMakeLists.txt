valved_add_bench(NAME bench_dds SOURCES bench_dds.cpp LIBS valved::dds)
# Cameras over DDS: capture stamp -> vision result, against the in-process simulator's cameras.
valved_add_bench(NAME bench_dds_camera SOURCES bench_dds_camera.cpp
                 LIBS valved::dds_camera valved::backend_sim valved::scene_loader valved::drivers)
