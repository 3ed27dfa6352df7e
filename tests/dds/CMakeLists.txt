# DDS layer tests: real participants on loopback (ctest sets CYCLONEDDS_URI to
# etc/cyclonedds-loopback.xml), valvectl run as a separate process.
valved_add_test(NAME dds_messages_test SOURCES dds_messages_test.cpp LIBS valved::dds TIMEOUT 60 LABELS dds)
valved_add_test(NAME dds_endpoint_test SOURCES dds_endpoint_test.cpp LIBS valved::dds TIMEOUT 120 LABELS dds)
add_dependencies(dds_endpoint_test valvectl)
# DDS Security: a throwaway openssl PKI (make_test_pki.sh), a secured endpoint here, and valvectl
# and dds_probe (a participant that writes commands without waiting for a match) as intruders.
add_executable(dds_probe dds_probe.cpp)
target_link_libraries(dds_probe PRIVATE valved::dds)
set_target_properties(dds_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
valved_add_test(NAME dds_security_test SOURCES dds_security_test.cpp LIBS valved::dds TIMEOUT 300 LABELS dds)
add_dependencies(dds_security_test valvectl dds_probe)
# Cameras over DDS end to end in one process: ImageServer on the simulator's frames -> DdsCamera.
valved_add_test(NAME dds_camera_test SOURCES dds_camera_test.cpp
                LIBS valved::dds_camera valved::backend_sim valved::scene_loader TIMEOUT 120 LABELS dds)
