foliate_add_test(test_leaves SOURCES test_leaf.cpp LIBS foliate::leaves)
