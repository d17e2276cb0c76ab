foliate_add_test(test_baseline SOURCES test_offset_foliation.cpp LIBS foliate::baseline foliate::metrics foliate::mesh)
