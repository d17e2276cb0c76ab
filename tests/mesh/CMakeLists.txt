foliate_add_test(test_mesh_measures SOURCES test_measures.cpp test_marching_tetrahedra.cpp test_self_intersections.cpp LIBS foliate::mesh foliate::metrics)
