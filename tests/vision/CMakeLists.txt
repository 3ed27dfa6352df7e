# Tests of vision. valved_add_test() is defined in tests/CMakeLists.txt.
