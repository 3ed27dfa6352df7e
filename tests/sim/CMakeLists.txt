# Tests of the simulator. valved_add_test() is defined in tests/CMakeLists.txt.
