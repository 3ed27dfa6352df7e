# valved::backend_sim: the simulator as the daemon's robot and cameras, and what the simulator's
# drivers translate (valve names and numbers). The daemon's one link to valved::sim
# (and to the scene loader, which it passes on).
add_library(valved_backend_sim src/backend_sim.cpp src/sim_mapping.cpp)
add_library(valved::backend_sim ALIAS valved_backend_sim)
target_include_directories(valved_backend_sim PUBLIC include)
target_link_libraries(valved_backend_sim PUBLIC valved::backend valved::config valved::drivers valved::sim
                                                valved::scene_loader valved::rt)
