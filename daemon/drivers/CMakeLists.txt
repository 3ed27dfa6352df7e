# valved::drivers: what drives the control core: the shared driver shell (core, camera
# pipelines, operator commands), and the real-time daemon (threads, status, DDS, systemd).
add_library(valved_drivers src/camera_pipeline.cpp src/daemon_annotate.cpp src/daemon_runtime.cpp
                           src/daemon_valve_names.cpp src/driver_shell.cpp src/planner_thread.cpp src/systemd_notify.cpp)
add_library(valved::drivers ALIAS valved_drivers)
target_include_directories(valved_drivers PUBLIC include)
target_link_libraries(valved_drivers PUBLIC valved::config valved::dds valved::backend valved::fsm valved::vision
                                            valved::kinematics valved::rt Threads::Threads
                                     PRIVATE PkgConfig::SYSTEMD opencv_imgproc opencv_imgcodecs)
