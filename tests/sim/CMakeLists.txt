# Tests of the simulator. valved_add_test() is defined in tests/CMakeLists.txt.
valved_add_test(NAME sim_test
                SOURCES world_test.cpp valve_physics_test.cpp operator_test.cpp render_truth_test.cpp
                        scene_loader_test.cpp
                LIBS valved::sim valved::daemon valved_test_alloc TIMEOUT 120 LABELS sim)
