add_library(foliate_inversion inversion.cpp)
add_library(foliate::inversion ALIAS foliate_inversion)
target_link_libraries(foliate_inversion PUBLIC foliate::mesh PRIVATE $<BUILD_INTERFACE:foliate_warnings>)
