# Tests of the simulator. valved_add_test() is defined in tests/CMakeLists.txt.
# The robot and scene loaders the tests and benches use, built from the daemon's sources alone,
# so the simulator's tests do not wait on the rest of the daemon.
add_library(valved_sim_loaders STATIC
  ${PROJECT_SOURCE_DIR}/daemon/src/scene_loader.cpp ${PROJECT_SOURCE_DIR}/daemon/src/robot_loader.cpp
  ${PROJECT_SOURCE_DIR}/daemon/src/config_reader.cpp ${PROJECT_SOURCE_DIR}/daemon/src/yaml_node.cpp)
target_include_directories(valved_sim_loaders PUBLIC ${PROJECT_SOURCE_DIR}/daemon/include)
target_link_libraries(valved_sim_loaders PUBLIC valved::sim PRIVATE PkgConfig::YAML)

valved_add_test(NAME sim_test
                SOURCES world_test.cpp valve_physics_test.cpp operator_test.cpp render_truth_test.cpp
                        scene_loader_test.cpp render_order_test.cpp
                LIBS valved::sim valved_sim_loaders valved_test_alloc TIMEOUT 120 LABELS sim)
