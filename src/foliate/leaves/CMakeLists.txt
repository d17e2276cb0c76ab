# containment.cpp is the only CGAL corefinement translation unit (slow to compile); pull_back.cpp moves the
# vertices of same-connectivity leaves; simplify.cpp is the only one with CGAL's edge collapse.
add_library(foliate_leaves leaf.cpp containment.cpp pull_back.cpp simplify.cpp)
add_library(foliate::leaves ALIAS foliate_leaves)
target_link_libraries(foliate_leaves PUBLIC foliate::flow foliate::inversion PRIVATE foliate::metrics CGAL::CGAL $<BUILD_INTERFACE:foliate_warnings>)
