valved_add_test(NAME config_test SOURCES config_test.cpp LIBS valved::daemon)
add_dependencies(config_test valved)
