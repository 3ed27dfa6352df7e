valved_add_test(NAME kinematics_kdl_test SOURCES kdl_agreement_test.cpp
                LIBS valved::kinematics valved::config ${orocos_kdl_LIBRARIES} TIMEOUT 120 LABELS kinematics)
target_include_directories(kinematics_kdl_test PRIVATE ${orocos_kdl_INCLUDE_DIRS})
valved_add_test(NAME kinematics_test SOURCES arm_clearance_test.cpp plane_clearance_test.cpp control_law_test.cpp forward_kinematics_test.cpp motions_test.cpp robot_loader_test.cpp
                LIBS valved::kinematics valved::config TIMEOUT 120 LABELS kinematics)
valved_add_test(NAME kinematics_alloc_test SOURCES allocation_test.cpp
                LIBS valved::kinematics valved::config valved_test_alloc TIMEOUT 60 LABELS kinematics)
valved_add_test(NAME kinematics_ik_test SOURCES inverse_kinematics_test.cpp
                LIBS valved::kinematics valved::config valved_test_alloc ${orocos_kdl_LIBRARIES} TIMEOUT 120
                LABELS kinematics)
target_include_directories(kinematics_ik_test PRIVATE ${orocos_kdl_INCLUDE_DIRS})
