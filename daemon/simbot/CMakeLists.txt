# valved::simbot: the simulator as a robot process on DDS (valve-simbot): valved::backend_sim's
# world behind Baxter's topics and behaviour (docs/dds-robot.md).
add_library(valved_simbot src/simbot.cpp)
add_library(valved::simbot ALIAS valved_simbot)
target_include_directories(valved_simbot PUBLIC include)
target_link_libraries(valved_simbot PUBLIC valved::backend_sim valved::dds valved::idl valved::config valved::rt)
