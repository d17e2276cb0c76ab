add_library(foliate_flow checkpoint.cpp driver.cpp)
add_library(foliate::flow ALIAS foliate_flow)
target_link_libraries(foliate_flow PUBLIC foliate::mesh PRIVATE foliate::inversion foliate::metrics $<BUILD_INTERFACE:foliate_warnings>)
