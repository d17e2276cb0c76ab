add_library(foliate_remesh remesh.cpp)
add_library(foliate::remesh ALIAS foliate_remesh)
target_link_libraries(foliate_remesh PUBLIC foliate::mesh PRIVATE CGAL::CGAL $<BUILD_INTERFACE:foliate_warnings>)
