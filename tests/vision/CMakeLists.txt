# Tests of vision (and of the shared camera renderer that makes their ground-truth frames).
# valved_add_test() is defined in tests/CMakeLists.txt.
if(NOT TARGET valved::vision OR NOT TARGET valved::sim)
  return()
endif()
set(vision_test_libs valved::vision valved::sim valved_test_alloc)
valved_add_test(NAME vision_camera_renderer_test SOURCES camera_renderer_test.cpp LIBS ${vision_test_libs} TIMEOUT 120)
valved_add_test(NAME vision_camera_model_test SOURCES camera_model_test.cpp LIBS ${vision_test_libs} TIMEOUT 60)
valved_add_test(NAME vision_led_detector_test SOURCES led_detector_test.cpp LIBS ${vision_test_libs} TIMEOUT 240)
valved_add_test(NAME vision_pose_estimator_test SOURCES pose_estimator_test.cpp LIBS ${vision_test_libs} TIMEOUT 120)
valved_add_test(NAME vision_estimate_filter_test SOURCES estimate_filter_test.cpp LIBS ${vision_test_libs} TIMEOUT 60)
valved_add_test(NAME vision_frame_processor_test SOURCES frame_processor_test.cpp LIBS ${vision_test_libs} TIMEOUT 120)
valved_add_test(NAME vision_rim_fit_test SOURCES rim_fit_test.cpp LIBS ${vision_test_libs} TIMEOUT 120)
valved_add_test(NAME vision_led_glare_test SOURCES led_glare_test.cpp LIBS ${vision_test_libs} TIMEOUT 240)
valved_add_test(NAME vision_hard_split_test SOURCES hard_split_test.cpp LIBS ${vision_test_libs} TIMEOUT 240)
foreach(t vision_camera_renderer_test vision_camera_model_test vision_led_detector_test vision_pose_estimator_test
          vision_estimate_filter_test vision_frame_processor_test vision_rim_fit_test
          vision_led_glare_test vision_hard_split_test)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
# The paper's detector on the paper scene's hand-camera frames (the simulator's world, the scene loader).
valved_add_test(NAME vision_paper_detector_test SOURCES paper_detector_test.cpp
                LIBS ${vision_test_libs} valved::config valved::scene_loader TIMEOUT 240)
target_include_directories(vision_paper_detector_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
