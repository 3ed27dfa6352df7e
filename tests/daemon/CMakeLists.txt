valved_add_test(NAME config_test SOURCES config_test.cpp LIBS valved::config valved::scene_loader valved::sim)
valved_add_test(NAME config_defaults_test SOURCES config_defaults_test.cpp LIBS valved::config)
valved_add_test(NAME config_base_test SOURCES config_base_test.cpp LIBS valved::config)
add_dependencies(config_test valved)
# The daemon's threads against the simulator, and the binary as a child process (issue 7, 8).
valved_add_test(NAME daemon_runtime_test SOURCES daemon_runtime_test.cpp LIBS valved::drivers valved::backend_sim valved::scene_loader valved_test_alloc TIMEOUT 600 LABELS daemon)
valved_add_test(NAME daemon_process_test SOURCES daemon_process_test.cpp TIMEOUT 300 LABELS daemon)
add_dependencies(daemon_process_test valved valvectl)
valved_add_test(NAME daemon_camera_test SOURCES daemon_camera_test.cpp LIBS valved::backend_camera TIMEOUT 60 LABELS daemon)
# OpenCV's capture probes USB cameras through libgphoto2, whose port plugin keeps what it
# allocates (tests/sanitizers/lsan.supp); its frames are found only by the slow unwinder, so
# this test alone runs with it under ASan.
if(VALVED_SANITIZE MATCHES "address")
  set_property(TEST daemon_camera_test APPEND PROPERTY ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:fast_unwind_on_malloc=0")
endif()
valved_add_test(NAME driver_shell_test SOURCES driver_shell_test.cpp LIBS valved::lockstep valved::scene_loader TIMEOUT 60)
valved_add_test(NAME planner_thread_test SOURCES planner_thread_test.cpp LIBS valved::drivers valved::config TIMEOUT 60 LABELS daemon)
valved_add_test(NAME lockstep_latency_test SOURCES lockstep_latency_test.cpp LIBS valved::lockstep valved::scene_loader TIMEOUT 120)
valved_add_test(NAME lockstep_trial_test SOURCES lockstep_trial_test.cpp LIBS valved::lockstep valved::scene_loader TIMEOUT 300)
# The fault matrix's camera faults in lock-step (make faults runs the whole table).
valved_add_test(NAME lockstep_fault_test SOURCES lockstep_fault_test.cpp LIBS valved::lockstep valved::scene_loader TIMEOUT 300)
# Issue 23 part 4: heap, allocations and descriptors flat over a long lock-step schedule.
valved_add_test(NAME sim_backend_loop_test SOURCES sim_backend_loop_test.cpp LIBS valved::backend_sim valved::scene_loader TIMEOUT 120 LABELS daemon)
valved_add_test(NAME lockstep_soak_test SOURCES lockstep_soak_test.cpp LIBS valved::lockstep valved::scene_loader valved_test_alloc TIMEOUT 300)
# valve-eval and valve-vision as a user runs them.
valved_add_test(NAME tools_test SOURCES tools_test.cpp TIMEOUT 120)
add_dependencies(tools_test valve-eval valve-vision)
valved_add_test(NAME eval_plots_test SOURCES eval_plots_test.cpp LIBS valved::eval_plots TIMEOUT 60)
# Cameras over DDS, the pure parts: Image_ -> BGR, rejections, stamps, topic keys, the two-stream rule.
valved_add_test(NAME dds_camera_unit_test SOURCES image_message_test.cpp camera_stream_rule_test.cpp
                LIBS valved::dds_camera valved::config TIMEOUT 60 LABELS daemon)
# The daemon's cameras over DDS, served by ImageServers on the simulator's frames in the same process.
valved_add_test(NAME daemon_dds_camera_test SOURCES daemon_dds_camera_test.cpp
                LIBS valved::drivers valved::dds_camera valved::backend_sim valved::scene_loader opencv_imgproc TIMEOUT 120
                LABELS daemon)
# The robot over DDS (issue 22): the backend against a stand-in Baxter on loopback.
valved_add_test(NAME dds_robot_backend_test SOURCES dds_robot_backend_test.cpp LIBS valved::backend_dds_robot valved_test_alloc TIMEOUT 120 LABELS daemon dds)
# ... and through two processes: valve-simbot and valved (backend.kind: dds) on loopback.
valved_add_test(NAME dds_robot_process_test SOURCES dds_robot_process_test.cpp LIBS valved::dds valved::config TIMEOUT 300 LABELS daemon dds)
add_dependencies(dds_robot_process_test valved valvectl valve-simbot)
