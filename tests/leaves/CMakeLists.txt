foliate_add_test(test_leaves SOURCES test_leaf.cpp test_containment.cpp test_simplify.cpp LIBS foliate::leaves foliate::metrics)
