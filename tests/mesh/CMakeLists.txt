foliate_add_test(test_mesh_measures SOURCES test_measures.cpp LIBS foliate::mesh)
foliate_add_test(test_mesh_io SOURCES test_io.cpp LIBS foliate::mesh)
foliate_add_test(test_mesh_validate SOURCES test_validate.cpp LIBS foliate::mesh)
foliate_add_test(test_mesh_injection SOURCES test_injection.cpp LIBS foliate::mesh)
