set(mapping_tests test_triangle_bvh.cpp test_same_triangulation.cpp test_volume_map.cpp test_leaf_field.cpp
    test_point_file_deformation.cpp)
set(mapping_libs foliate::mapping foliate::metrics foliate::mesh OpenVDB::openvdb)
# The end-to-end case needs the flow backends.
if(TARGET foliate::pipeline)
  list(APPEND mapping_tests test_map_pipeline.cpp)
  list(APPEND mapping_libs foliate::pipeline)
endif()
foliate_add_test(test_mapping SOURCES ${mapping_tests} LIBS ${mapping_libs})
