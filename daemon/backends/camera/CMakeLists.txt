# valved::backend_camera: a camera read through OpenCV's capture (a device, a file or a URL).
add_library(valved_backend_camera src/backend_opencv_camera.cpp)
add_library(valved::backend_camera ALIAS valved_backend_camera)
target_include_directories(valved_backend_camera PUBLIC include)
target_link_libraries(valved_backend_camera PUBLIC valved::backend valved::config PRIVATE opencv_videoio)
