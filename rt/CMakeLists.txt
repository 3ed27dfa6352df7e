# valved::rt: threads, periodic timing and the lock-free hand-off queues. The queues are header-only
# (so a test can build them with a different sanitizer); the loop and RT set-up are compiled.
file(GLOB rt_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(valved_rt ${rt_sources})
add_library(valved::rt ALIAS valved_rt)
target_include_directories(valved_rt PUBLIC include)
target_link_libraries(valved_rt PUBLIC Threads::Threads)
