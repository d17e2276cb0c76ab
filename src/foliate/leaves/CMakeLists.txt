add_library(foliate_leaves leaf.cpp)
add_library(foliate::leaves ALIAS foliate_leaves)
target_link_libraries(foliate_leaves PUBLIC foliate::flow foliate::inversion PRIVATE foliate_warnings)
