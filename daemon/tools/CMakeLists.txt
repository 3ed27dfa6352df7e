# Command-line tools: every daemon/tools/<name>.cpp becomes the executable build/bin/<name>
# (valve-kin, valve-vision, valve-eval, valvectl, ...), linked to valved::daemon.
file(GLOB tool_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${tool_sources})
  get_filename_component(tool ${src} NAME_WE)
  add_executable(${tool} ${src})
  target_link_libraries(${tool} PRIVATE valved::daemon opencv_imgcodecs)
endforeach()
