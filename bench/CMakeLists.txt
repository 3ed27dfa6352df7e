# Every benchmark executable registers itself with valved_add_bench(); `make bench` runs
# each one with --json=FILE and scripts/collect-bench merges the files into
# build/bench-results.json (a flat name -> number map).
set(VALVED_BENCHES "" CACHE INTERNAL "")
add_library(valved_bench_report INTERFACE)
add_library(valved::bench_report ALIAS valved_bench_report)
target_include_directories(valved_bench_report INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)

function(valved_add_bench)
  cmake_parse_arguments(B "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${B_NAME} ${B_SOURCES})
  target_link_libraries(${B_NAME} PRIVATE ${B_LIBS} valved::bench_report)
  target_compile_definitions(${B_NAME} PRIVATE VALVED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(VALVED_BENCHES ${VALVED_BENCHES} ${B_NAME} CACHE INTERNAL "")
endfunction()

foreach(module rt kinematics vision sim fsm daemon dds)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# The list of bench executables, read by scripts/run-benches.
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/bench-list.txt CONTENT "$<JOIN:${VALVED_BENCHES},\n>\n")
