valved_add_test(NAME fsm_machine_test SOURCES machine_test.cpp LIBS valved::fsm)
valved_add_test(NAME fsm_alignment_test SOURCES alignment_test.cpp LIBS valved::fsm)
valved_add_test(NAME fsm_control_core_test SOURCES control_core_test.cpp LIBS valved::daemon valved::fsm valved_test_alloc)
valved_add_test(NAME fsm_posture_plan_test SOURCES posture_plan_test.cpp LIBS valved::daemon valved::fsm)
