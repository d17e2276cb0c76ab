foliate_add_test(test_core SOURCES test_atomic_file.cpp test_memory_bound.cpp test_sha256.cpp LIBS foliate::core)
