valved_add_test(NAME fsm_machine_test SOURCES machine_test.cpp LIBS valved::fsm)
valved_add_test(NAME fsm_alignment_test SOURCES alignment_test.cpp LIBS valved::fsm)
