# valved::scene_loader: the simulator's scenes (etc/scenes/*.yaml) as sim::Scene, and scene
# families (etc/scenes/families/*.yaml) as sim::SceneFamily.
add_library(valved_scene_loader src/scene_loader.cpp src/family_loader.cpp)
add_library(valved::scene_loader ALIAS valved_scene_loader)
target_include_directories(valved_scene_loader PUBLIC include)
target_link_libraries(valved_scene_loader PUBLIC valved::sim valved::kinematics PRIVATE valved::config)
