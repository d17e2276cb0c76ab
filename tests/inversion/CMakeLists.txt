foliate_add_test(test_inversion SOURCES test_inversion.cpp LIBS foliate::inversion)
