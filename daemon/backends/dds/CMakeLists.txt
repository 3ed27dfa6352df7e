# valved::backend_dds_robot: Baxter over DDS (backend.kind: dds), the topics its ROS 2 bridge
# publishes (docs/dds-robot.md): joint states in, VELOCITY-mode joint commands and head pan
# targets out, the robot's enable / e-stop state in.
add_library(valved_backend_dds_robot src/backend_dds_robot.cpp src/joint_state_check.cpp)
add_library(valved::backend_dds_robot ALIAS valved_backend_dds_robot)
target_include_directories(valved_backend_dds_robot PUBLIC include)
target_link_libraries(valved_backend_dds_robot PUBLIC valved::backend valved::config valved::dds valved::idl
                                                      valved::rt)
