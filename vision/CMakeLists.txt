# valved::vision: LED detection (the paper's four steps and a fast path), coplanar pose, the
# valve angles of eqs. (1)-(3) and the estimate filter of sec. 4. Pure logic: no threads, no I/O.
# valved::camera: the one camera model (vision/camera_model.hpp), with nothing but Eigen, so the
# simulator and the control core use the very type the pipeline does.
add_library(valved_camera src/camera_model.cpp)
add_library(valved::camera ALIAS valved_camera)
target_include_directories(valved_camera PUBLIC include)
target_link_libraries(valved_camera PUBLIC Eigen3::Eigen)

file(GLOB vision_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER vision_sources EXCLUDE REGEX ".*/src/camera_model\\.cpp$")
add_library(valved_vision ${vision_sources})
add_library(valved::vision ALIAS valved_vision)
target_include_directories(valved_vision PUBLIC include PRIVATE src)
target_link_libraries(valved_vision PUBLIC valved::camera Eigen3::Eigen opencv_core opencv_imgproc opencv_calib3d)
