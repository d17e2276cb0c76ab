# The input stage: guarded reading and writing of mesh files (one source per format), validation with its
# repairs, --repair (mesh_repair.cpp, the only source here with CGAL) and the injection point.
add_library(foliate_input io.cpp off.cpp obj.cpp ply.cpp stl.cpp validate.cpp repair.cpp mesh_repair.cpp injection.cpp)
add_library(foliate::input ALIAS foliate_input)
target_link_libraries(foliate_input PUBLIC foliate::mesh foliate::core PRIVATE foliate::metrics CGAL::CGAL $<BUILD_INTERFACE:foliate_warnings>)
