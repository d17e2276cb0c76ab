add_library(foliate_mesh measures.cpp shapes.cpp marching_tetrahedra.cpp detail/self_intersections.cpp cgal_bridge.cpp)
add_library(foliate::mesh ALIAS foliate_mesh)
target_link_libraries(foliate_mesh PUBLIC foliate::core PRIVATE CGAL::CGAL $<BUILD_INTERFACE:foliate_warnings>)
