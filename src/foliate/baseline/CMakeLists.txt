# The naive offset baseline of the benchmarks (docs/benchmarks.md). OpenVDB is confined to the .cpp (slow to
# compile).
add_library(foliate_baseline offset_foliation.cpp)
add_library(foliate::baseline ALIAS foliate_baseline)
target_link_libraries(foliate_baseline PUBLIC foliate::mesh PRIVATE foliate::levelset OpenVDB::openvdb $<BUILD_INTERFACE:foliate_warnings>)
