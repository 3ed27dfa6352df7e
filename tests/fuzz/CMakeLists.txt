# Fuzz targets (issue 23). Each fuzz_<target>.cpp defines LLVMFuzzerTestOneInput and is built
# twice: as fuzz_<target>_replay_test, a GoogleTest in every build that replays
# regressions/<target>/ and the target's seed corpus (so each crash found stays a test in CI),
# and, with VALVED_FUZZ (clang), as the libFuzzer executable fuzz_<target> that `make fuzz`
# runs (scripts/run-fuzz reads fuzz-targets.txt for each target's corpus folders).
set(fuzz_list "")
function(valved_add_fuzz)
  cmake_parse_arguments(F "" "NAME" "LIBS;CORPUS" ${ARGN})
  set(dirs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${F_NAME})
  foreach(c ${F_CORPUS})
    list(APPEND dirs ${PROJECT_SOURCE_DIR}/${c})
  endforeach()
  string(REPLACE ";" ":" dirs_colon "${dirs}")
  string(REPLACE ";" " " dirs_space "${dirs}")

  valved_add_test(NAME fuzz_${F_NAME}_replay_test SOURCES fuzz_${F_NAME}.cpp fuzz_replay_main.cpp
                  LIBS ${F_LIBS} TIMEOUT 120 LABELS fuzz)
  target_compile_definitions(fuzz_${F_NAME}_replay_test PRIVATE FUZZ_INPUT_DIRS="${dirs_colon}")
  target_include_directories(fuzz_${F_NAME}_replay_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

  if(VALVED_FUZZ)
    add_executable(fuzz_${F_NAME} fuzz_${F_NAME}.cpp)
    target_link_libraries(fuzz_${F_NAME} PRIVATE ${F_LIBS})
    target_include_directories(fuzz_${F_NAME} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(fuzz_${F_NAME} PRIVATE VALVED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_options(fuzz_${F_NAME} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${F_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    set(fuzz_list "${fuzz_list}fuzz_${F_NAME} ${dirs_space}\n" PARENT_SCOPE)
  endif()
endfunction()

valved_add_fuzz(NAME config LIBS valved::config CORPUS etc)
valved_add_fuzz(NAME scene LIBS valved::config valved::scene_loader valved::sim CORPUS etc/scenes)
valved_add_fuzz(NAME operator_command LIBS valved::dds valved::config CORPUS tests/fuzz/seeds/operator_command)
valved_add_fuzz(NAME dds_samples LIBS valved::dds valved::dds_camera valved::backend_dds_robot valved::config
                CORPUS tests/fuzz/seeds/dds_samples)
valved_add_fuzz(NAME led_detector LIBS valved::vision CORPUS tests/fuzz/seeds/led_detector)
valved_add_fuzz(NAME pose_solver LIBS valved::vision CORPUS tests/fuzz/seeds/pose_solver)

if(VALVED_FUZZ)
  file(WRITE ${CMAKE_BINARY_DIR}/fuzz-targets.txt "${fuzz_list}")
endif()
