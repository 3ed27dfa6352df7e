# DDS layer tests: real participants on loopback (ctest sets CYCLONEDDS_URI to
# etc/cyclonedds-loopback.xml), valvectl run as a separate process.
valved_add_test(NAME dds_messages_test SOURCES dds_messages_test.cpp LIBS valved::daemon TIMEOUT 60 LABELS dds)
valved_add_test(NAME dds_endpoint_test SOURCES dds_endpoint_test.cpp LIBS valved::daemon TIMEOUT 120 LABELS dds)
add_dependencies(dds_endpoint_test valvectl)
