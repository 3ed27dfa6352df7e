# Tests of the real-time layer. valved_add_test() is defined in tests/CMakeLists.txt.
valved_add_test(NAME rt_queue_test
  SOURCES spsc_queue_test.cpp latest_value_test.cpp latency_histogram_test.cpp
  LIBS valved::rt TIMEOUT 60 LABELS rt)
valved_add_test(NAME rt_loop_test
  SOURCES periodic_loop_test.cpp rt_setup_test.cpp periodic_thread_test.cpp idle_poller_test.cpp
  LIBS valved::rt valved_test_alloc TIMEOUT 120 LABELS rt)
valved_add_test(NAME rt_queue_stress_test SOURCES queue_stress_test.cpp LIBS valved::rt TIMEOUT 120 LABELS rt)

# The same stress test under ThreadSanitizer, inside the normal build: the queues are header-only,
# so only this executable needs instrumenting. Skipped when the whole build already uses a sanitizer
# (TSan cannot be combined with ASan).
if(NOT VALVED_SANITIZE)
  valved_add_test(NAME rt_queue_stress_test_tsan SOURCES queue_stress_test.cpp
    LIBS Threads::Threads TIMEOUT 180 LABELS "rt;tsan")
  target_include_directories(rt_queue_stress_test_tsan PRIVATE ${PROJECT_SOURCE_DIR}/rt/include)
  target_compile_options(rt_queue_stress_test_tsan PRIVATE -fsanitize=thread -fno-omit-frame-pointer -g -O1)
  target_link_options(rt_queue_stress_test_tsan PRIVATE -fsanitize=thread)
  set_property(TEST rt_queue_stress_test_tsan APPEND PROPERTY ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1 exitcode=66")
endif()
