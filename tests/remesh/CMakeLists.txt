foliate_add_test(test_remesh SOURCES test_remesh.cpp LIBS foliate::remesh foliate::mesh)
