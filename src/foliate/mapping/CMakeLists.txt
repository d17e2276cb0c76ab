add_library(foliate_mapping detail/triangle_bvh.cpp same_triangulation.cpp volume_map.cpp leaf_field.cpp point_file.cpp deformation.cpp
            leaf_field_vdb.cpp)
add_library(foliate::mapping ALIAS foliate_mapping)
target_link_libraries(foliate_mapping PUBLIC foliate::mesh foliate::core foliate::leaves
                      PRIVATE foliate::metrics OpenVDB::openvdb TBB::tbb $<BUILD_INTERFACE:foliate_warnings>)
