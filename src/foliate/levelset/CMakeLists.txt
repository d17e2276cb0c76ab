# The narrow-band level-set backend on OpenVDB. OpenVDB is confined to the .cpp files (slow to compile);
# potential_solver.cpp is plain C++ with TBB.
add_library(foliate_levelset levelset_backend.cpp potential_solver.cpp)
add_library(foliate::levelset ALIAS foliate_levelset)
target_link_libraries(foliate_levelset PUBLIC foliate::flow foliate::mesh foliate::inversion
                      PRIVATE OpenVDB::openvdb TBB::tbb $<BUILD_INTERFACE:foliate_warnings>)
