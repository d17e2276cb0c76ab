# tet_meshing.cpp is the only Mesh_3 translation unit (slow to compile); surface_projection.cpp holds the AABB tree;
# surgery.cpp the SDF and the hole filling (Section 2.9).
add_library(foliate_fem fem_backend.cpp tet_meshing.cpp tet_potential.cpp tet_repair.cpp surface_ops.cpp surface_projection.cpp
                        surgery.cpp)
add_library(foliate::fem ALIAS foliate_fem)
target_link_libraries(foliate_fem PUBLIC foliate::flow
                      PRIVATE foliate::inversion foliate::remesh CGAL::CGAL foliate::cholmod Spectra::Spectra
                              $<BUILD_INTERFACE:foliate_warnings>)
