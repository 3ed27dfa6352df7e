valved_add_test(NAME fsm_machine_test
  SOURCES machine_test.cpp search_steps_test.cpp zoom_step_test.cpp estimate_align_steps_test.cpp
          insert_turn_steps_test.cpp leave_steps_test.cpp
  LIBS valved::fsm)
valved_add_test(NAME fsm_valve_layout_test SOURCES valve_layout_test.cpp LIBS valved::fsm)
valved_add_test(NAME fsm_alignment_test SOURCES alignment_test.cpp LIBS valved::fsm)
valved_add_test(NAME fsm_control_core_test SOURCES control_core_test.cpp LIBS valved::config valved::fsm valved_test_alloc)
valved_add_test(NAME fsm_posture_plan_test SOURCES posture_plan_test.cpp LIBS valved::config valved::fsm)
valved_add_test(NAME fsm_normal_vote_test SOURCES normal_vote_test.cpp LIBS valved::fsm)
valved_add_test(NAME fsm_planner_test SOURCES planner_test.cpp LIBS valved::config valved::fsm)
