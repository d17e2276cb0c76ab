foliate_add_test(test_mesh_measures SOURCES test_measures.cpp LIBS foliate::mesh)
