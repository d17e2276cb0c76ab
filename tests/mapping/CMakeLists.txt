foliate_add_test(test_mapping SOURCES test_triangle_bvh.cpp test_same_triangulation.cpp test_volume_map.cpp
                 test_leaf_field.cpp test_point_file_deformation.cpp LIBS foliate::mapping foliate::metrics foliate::mesh OpenVDB::openvdb)
