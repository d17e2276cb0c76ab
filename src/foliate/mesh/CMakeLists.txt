add_library(foliate_mesh measures.cpp shapes.cpp io.cpp validate.cpp injection.cpp detail/self_intersections.cpp
            detail/cgal_mesh.cpp)
add_library(foliate::mesh ALIAS foliate_mesh)
target_link_libraries(foliate_mesh PUBLIC foliate::core PRIVATE CGAL::CGAL foliate_warnings)
