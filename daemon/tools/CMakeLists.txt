# valved::eval_plots: valve-eval's plots (the paper's Fig. 12-14, failure reasons) as SVG.
add_library(valved_eval_plots src/eval_plots.cpp src/condition_table.cpp)
add_library(valved::eval_plots ALIAS valved_eval_plots)
target_include_directories(valved_eval_plots PUBLIC include)

# Command-line tools, each build/bin/<name> from <name>.cpp with the parts it uses.
add_executable(valve-eval valve-eval.cpp)
target_link_libraries(valve-eval PRIVATE valved::config valved::scene_loader valved::lockstep valved::eval_plots
                                         valved::sim opencv_imgcodecs)
add_executable(valve-soak valve-soak.cpp)
target_link_libraries(valve-soak PRIVATE valved::config valved::scene_loader valved::lockstep)
add_executable(valve-kin valve-kin.cpp)
target_link_libraries(valve-kin PRIVATE valved::config valved::kinematics)
add_executable(valve-vision valve-vision.cpp)
target_link_libraries(valve-vision PRIVATE valved::config valved::drivers opencv_imgcodecs)
add_executable(valvectl valvectl.cpp)
target_link_libraries(valvectl PRIVATE valved::config valved::dds)
add_executable(valve-simbot valve-simbot.cpp)
target_link_libraries(valve-simbot PRIVATE valved::config valved::scene_loader valved::simbot valved::dds
                                           valved::dds_camera)
