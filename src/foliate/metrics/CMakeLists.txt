add_library(foliate_metrics shape_moments.cpp nesting.cpp distance.cpp)
add_library(foliate::metrics ALIAS foliate_metrics)
target_link_libraries(foliate_metrics PUBLIC foliate::mesh PRIVATE CGAL::CGAL $<BUILD_INTERFACE:foliate_warnings>)
