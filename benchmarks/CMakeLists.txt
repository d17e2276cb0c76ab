# Benchmarks, configured with -DFOLIATE_BUILD_BENCHMARKS=ON (docs/benchmarks.md):
#   foliate_bench  the harness: runs benchmarks/manifest.json through the foliate tool, one process per run
#   foliate_micro  Google Benchmark micro-benchmarks of the hot kernels (every benchmarks/micro_*.cpp)
#   foliate_solver_comparison  the level-set potential solve against OpenVDB's tools::poisson
#   foliate_same_triangulation  the same-triangulation transports side by side on one foliation
#   foliate_tet_meshers  Mesh_3 criteria and (with Debian's libgmsh-dev) Gmsh HXT on the FEM's first surfaces
#   ctest entry bench_quick (label bench_quick): `foliate_bench --quick --check`
if(NOT TARGET foliate OR NOT TARGET foliate::pipeline)
  message(STATUS "foliate: benchmarks not built yet (the foliate tool is missing)")
  return()
endif()

add_executable(foliate_bench harness.cpp)
target_link_libraries(foliate_bench PRIVATE foliate::baseline foliate::metrics foliate::input foliate::mesh CLI11::CLI11 nlohmann_json::nlohmann_json foliate_warnings)
target_compile_definitions(foliate_bench PRIVATE
  FOLIATE_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  FOLIATE_BENCH_TOOL="$<TARGET_FILE:foliate>"
  FOLIATE_BENCH_DATA="${FOLIATE_DATA_DIR}"
  FOLIATE_BENCH_WORK="${CMAKE_CURRENT_BINARY_DIR}/work")
add_dependencies(foliate_bench foliate)

file(GLOB micro_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/micro_*.cpp")
add_executable(foliate_micro ${micro_sources})
target_link_libraries(foliate_micro PRIVATE benchmark::benchmark_main foliate::pipeline foliate::fem
                      foliate::levelset foliate::remesh foliate::metrics foliate::inversion foliate::mesh
                      foliate_warnings)

# The potential solve against OpenVDB's stock tools::poisson (docs/levelset.md).
add_executable(foliate_solver_comparison solver_comparison.cpp)
target_link_libraries(foliate_solver_comparison PRIVATE foliate::levelset foliate::inversion foliate::mesh
                      OpenVDB::openvdb CLI11::CLI11 foliate_warnings)

# Same-triangulation transports side by side (docs/mapping.md).
add_executable(foliate_same_triangulation same_triangulation.cpp)
target_link_libraries(foliate_same_triangulation PRIVATE foliate::pipeline foliate::mapping foliate::input
                      foliate::mesh CLI11::CLI11 foliate_warnings)

# Tet generation side by side (docs/fem.md). Gmsh is optional: the comparison only, never the backend.
add_executable(foliate_tet_meshers tet_meshers.cpp)
target_link_libraries(foliate_tet_meshers PRIVATE foliate::fem foliate::input foliate::inversion foliate::mesh
                      CLI11::CLI11 foliate_warnings)
find_library(FOLIATE_GMSH_LIBRARY gmsh)
find_path(FOLIATE_GMSH_INCLUDE gmsh.h)
if(FOLIATE_GMSH_LIBRARY AND FOLIATE_GMSH_INCLUDE)
  target_compile_definitions(foliate_tet_meshers PRIVATE FOLIATE_HAVE_GMSH)
  target_include_directories(foliate_tet_meshers SYSTEM PRIVATE "${FOLIATE_GMSH_INCLUDE}")
  target_link_libraries(foliate_tet_meshers PRIVATE "${FOLIATE_GMSH_LIBRARY}")
endif()

if(FOLIATE_BUILD_TESTS)
  # Two small cases per backend; checks that the results file is complete and that every run converged.
  add_test(NAME bench_quick
           COMMAND foliate_bench --quick --check --name quick
                   --results "${CMAKE_CURRENT_BINARY_DIR}/results" --work "${CMAKE_CURRENT_BINARY_DIR}/work")
  set_tests_properties(bench_quick PROPERTIES LABELS bench_quick TIMEOUT 400)
endif()
