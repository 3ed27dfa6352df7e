valved_add_bench(NAME bench_kinematics SOURCES kinematics_bench.cpp
                 LIBS valved::kinematics valved::config benchmark::benchmark ${orocos_kdl_LIBRARIES} valved_test_alloc)
target_include_directories(bench_kinematics PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${PROJECT_SOURCE_DIR}/tests/kinematics)
valved_add_bench(NAME bench_kinematics_ik SOURCES ik_bench.cpp
                 LIBS valved::kinematics valved::config ${orocos_kdl_LIBRARIES} valved_test_alloc)
target_include_directories(bench_kinematics_ik PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${PROJECT_SOURCE_DIR}/tests/kinematics)
