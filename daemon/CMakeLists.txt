# The daemon in parts, each a folder with its own CMakeLists.txt, targets and headers under
# include/daemon/<part>/ (dependencies first):
#   config/    valved::config: the configuration, YAML, the robot loader, config -> core parameters;
#              config/scene/ valved::scene_loader: scenes for the simulator (links valved::sim)
#   dds/       valved::dds: participant, endpoint, messages, security, QoS, client; the status and
#              operator-command types they carry
#   backends/  valved::backend: what a backend is (robot, camera, the daemon's clock);
#              backends/sim/ valved::backend_sim (the one way the daemon reaches valved::sim),
#              backends/camera/ valved::backend_camera (OpenCV capture), valved::dds_camera
#              (cameras over DDS, and the ImageServer a robot process serves them with),
#              backends/dds/ valved::backend_dds_robot (Baxter over DDS)
#   drivers/   valved::drivers: the shared driver shell, camera pipelines, the RT daemon;
#              drivers/lockstep/ valved::lockstep: the lock-step runner behind valve-eval
#   simbot/    valved::simbot: the simulator as a robot process on DDS (valve-simbot)
#   tools/     the command-line tools (and valved::eval_plots)
# and the executable valved (main.cpp).
add_subdirectory(config)
add_subdirectory(dds)
add_subdirectory(drivers)
add_subdirectory(backends)
add_subdirectory(drivers/lockstep)
add_subdirectory(simbot)

add_executable(valved main.cpp)
# The simulator (and its scene loader) only through the sim backend.
target_link_libraries(valved PRIVATE valved::config valved::drivers valved::backend_sim valved::backend_camera
                                     valved::dds_camera valved::backend_dds_robot)

add_subdirectory(tools)
