# Tests of the simulator. valved_add_test() is defined in tests/CMakeLists.txt.
# The robot and scene loaders are the daemon's config parts (valved::config, valved::scene_loader):
# the simulator's tests do not wait on the rest of the daemon.
valved_add_test(NAME sim_test
                SOURCES world_test.cpp valve_physics_test.cpp operator_test.cpp render_truth_test.cpp
                        scene_loader_test.cpp render_order_test.cpp task_check_test.cpp
                        scene_family_test.cpp family_loader_test.cpp appearance_test.cpp
                LIBS valved::sim valved::config valved::scene_loader valved_test_alloc TIMEOUT 120 LABELS sim)
