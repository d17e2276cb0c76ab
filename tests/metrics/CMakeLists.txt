foliate_add_test(test_metrics SOURCES test_moments.cpp test_nesting_distance.cpp LIBS foliate::metrics)
