foliate_add_test(test_core SOURCES test_atomic_file.cpp LIBS foliate::core)
