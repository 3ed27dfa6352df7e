# valved::backend_camera: a camera read through OpenCV's capture (a device, a file or a URL).
add_library(valved_backend_camera src/backend_opencv_camera.cpp)
add_library(valved::backend_camera ALIAS valved_backend_camera)
target_include_directories(valved_backend_camera PUBLIC include)
target_link_libraries(valved_backend_camera PUBLIC valved::backend valved::config PRIVATE opencv_videoio)

# valved::dds_camera: cameras over DDS (sensor_msgs Image_, Baxter's topics): DdsCamera and the
# Image_ <-> BGR conversion on the daemon's side, the camera request and Baxter's two-stream rule,
# and ImageServer, the robot's side (valve-simbot links it).
add_library(valved_dds_camera src/camera_dds.cpp src/camera_request.cpp src/dds_camera.cpp src/image_message.cpp
                              src/image_reject.cpp src/image_server.cpp)
add_library(valved::dds_camera ALIAS valved_dds_camera)
target_include_directories(valved_dds_camera PUBLIC include)
target_link_libraries(valved_dds_camera PUBLIC valved::backend valved::config valved::dds valved::idl
                                        PRIVATE opencv_imgproc)
