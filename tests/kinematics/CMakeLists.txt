valved_add_test(NAME kinematics_kdl_test SOURCES kdl_agreement_test.cpp
                LIBS valved::kinematics valved::daemon ${orocos_kdl_LIBRARIES} TIMEOUT 120 LABELS kinematics)
target_include_directories(kinematics_kdl_test PRIVATE ${orocos_kdl_INCLUDE_DIRS})
