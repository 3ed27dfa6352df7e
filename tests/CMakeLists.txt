# valved_add_test(NAME name SOURCES a.cpp ... LIBS valved::x ... [LABELS l] [TIMEOUT s])
# One gtest executable per call, registered with ctest as a whole (one process per
# executable keeps ctest -j2 from paying gtest start-up per case).
function(valved_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  set_target_properties(${T_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
  target_compile_definitions(${T_NAME} PRIVATE VALVED_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                VALVED_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  math(EXPR T_TIMEOUT "${T_TIMEOUT} * ${VALVED_TEST_TIMEOUT_SCALE}")
  set_tests_properties(${T_NAME} PROPERTIES TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/etc/cyclonedds-loopback.xml")
  if(T_LABELS)
    set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}")
    # valved_tests_<label> builds a label's tests alone: `make test-tsan` and CI's sanitizer
    # runs build only the tests they run.
    foreach(label ${T_LABELS})
      if(NOT TARGET valved_tests_${label})
        add_custom_target(valved_tests_${label})
      endif()
      add_dependencies(valved_tests_${label} ${T_NAME})
    endforeach()
  endif()
endfunction()

# Counting operator new: link it to prove a path does not allocate (see alloc_counter.hpp).
add_library(valved_test_alloc STATIC common/alloc_counter.cpp)
target_include_directories(valved_test_alloc PUBLIC common)

foreach(module rt kinematics vision sim fsm daemon dds systemd fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
