# The systemd unit (systemd-analyze verify and security) and the sd_notify wrapper.
valved_add_test(NAME systemd_unit_test SOURCES systemd_unit_test.cpp TIMEOUT 120 LABELS systemd)
# verify checks that ExecStart names an existing executable: point it at the daemon just built.
target_compile_definitions(systemd_unit_test PRIVATE VALVED_EXE="$<TARGET_FILE:valved>")
add_dependencies(systemd_unit_test valved)

# The wrapper alone, so this test does not wait for every module the daemon links.
valved_add_test(NAME systemd_notify_test
  SOURCES systemd_notify_test.cpp ${PROJECT_SOURCE_DIR}/daemon/drivers/src/systemd_notify.cpp
  LIBS PkgConfig::SYSTEMD TIMEOUT 60 LABELS systemd)
target_include_directories(systemd_notify_test PRIVATE ${PROJECT_SOURCE_DIR}/daemon/drivers/include)
