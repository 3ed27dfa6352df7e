# valved::lockstep: the control core and the simulator's world stepped in lock-step (valve-eval,
# the bench's trial recording).
add_library(valved_lockstep src/lockstep_runner.cpp src/lockstep_soak.cpp src/camera_faults.cpp)
add_library(valved::lockstep ALIAS valved_lockstep)
target_include_directories(valved_lockstep PUBLIC include)
target_link_libraries(valved_lockstep PUBLIC valved::config valved::drivers valved::backend_sim valved::sim
                                             valved::fsm)
