# valved::dds: the daemon's DDS side (Cyclone's C API): participant, topics, QoS, security, the
# endpoint the daemon runs, the client valvectl uses, and the status and command types they carry.
file(GLOB dds_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(valved_dds ${dds_sources})
add_library(valved::dds ALIAS valved_dds)
target_include_directories(valved_dds PUBLIC include)
target_link_libraries(valved_dds PUBLIC valved::config valved::idl CycloneDDS::ddsc PRIVATE valved::rt)
