// Tet generation side by side on the FEM backend's own first surfaces (issue on FEM speed): Mesh_3 at the
// backend's criteria and at coarser facet and cell criteria, and, where Gmsh is installed, its HXT mesher
// on the surface as it is (its triangles kept as the tet boundary). docs/fem.md quotes the table; run
// build/benchmarks/foliate_tet_meshers --help.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#ifdef FOLIATE_HAVE_GMSH
#include <gmsh.h>
#endif

#include "foliate/core/errors.hpp"
#include "foliate/fem/detail/tet_mesh.hpp"
#include "foliate/fem/fem_backend.hpp"
#include "foliate/input/injection.hpp"
#include "foliate/input/io.hpp"
#include "foliate/input/validate.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"

namespace foliate {
namespace {

struct Timing {
  std::string mesher;
  double seconds = 0.0;
  std::size_t vertices = 0, tets = 0;
  /// Tets whose volume over that of the regular tet with their RMS edge is below 0.01 (slivers and caps).
  std::size_t flat = 0;
  double min_quality = 1.0;
};

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void measure_quality(const std::vector<Vec3>& x, const std::vector<std::array<int, 4>>& tets, Timing& t) {
  t.tets = tets.size();
  for (const auto& k : tets) {
    const Vec3 &a = x[k[0]], &b = x[k[1]], &c = x[k[2]], &d = x[k[3]];
    const double volume = std::abs((b - a).dot((c - a).cross(d - a))) / 6.0;
    const double l2 = ((b - a).squaredNorm() + (c - a).squaredNorm() + (d - a).squaredNorm() +
                       (c - b).squaredNorm() + (d - b).squaredNorm() + (d - c).squaredNorm()) / 6.0;
    const double q = volume / (l2 * std::sqrt(l2)) * 6.0 * std::sqrt(2.0);  // 1 for a regular tet
    t.flat += q < 0.01;
    t.min_quality = std::min(t.min_quality, q);
  }
}

Timing mesh3(const SurfaceMesh& surface, const detail::TetMeshingParams& params, const std::string& label) {
  Interrupter never;
  Timing t{label};
  const auto start = std::chrono::steady_clock::now();
  const detail::TetMesh m = detail::generate_tet_mesh(surface, params, never);
  t.seconds = seconds_since(start);
  t.vertices = m.vertices.size();
  measure_quality(m.vertices, m.tets, t);
  return t;
}

#ifdef FOLIATE_HAVE_GMSH
/// Gmsh's HXT on the surface's own triangles. `refine` false: the boundary's Delaunay tets after boundary
/// recovery, no interior point and no optimization; true: Gmsh's defaults (sizes from the boundary edges).
Timing hxt(const SurfaceMesh& surface, bool refine) {
  Timing t{refine ? "HXT, sizes from the boundary" : "HXT, boundary points only"};
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::option::setNumber("General.NumThreads", 2);
  gmsh::option::setNumber("Mesh.Algorithm3D", 10);
  if (!refine) {
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
    gmsh::option::setNumber("Mesh.Optimize", 0);
  }
  const auto start = std::chrono::steady_clock::now();
  gmsh::model::add("surface");
  const int s = gmsh::model::addDiscreteEntity(2);
  std::vector<std::size_t> node_tags(surface.vertices.size()), face_tags(surface.faces.size()), face_nodes;
  std::vector<double> xyz;
  for (std::size_t i = 0; i < surface.vertices.size(); ++i) {
    node_tags[i] = i + 1;
    for (int c = 0; c < 3; ++c) xyz.push_back(surface.vertices[i][c]);
  }
  for (std::size_t f = 0; f < surface.faces.size(); ++f) {
    face_tags[f] = f + 1;
    for (int v : surface.faces[f]) face_nodes.push_back(std::size_t(v) + 1);
  }
  gmsh::model::mesh::addNodes(2, s, node_tags, xyz);
  gmsh::model::mesh::addElementsByType(s, 2, face_tags, face_nodes);
  const int loop = gmsh::model::geo::addSurfaceLoop({s});
  const int volume = gmsh::model::geo::addVolume({loop});
  gmsh::model::geo::synchronize();
  gmsh::model::mesh::generate(3);
  t.seconds = seconds_since(start);
  std::vector<std::size_t> tags, tet_tags, tet_nodes;
  std::vector<double> coords, parametric;
  gmsh::model::mesh::getNodes(tags, coords, parametric, -1, -1, true, false);
  gmsh::model::mesh::getElementsByType(4, tet_tags, tet_nodes, volume);
  std::size_t max_tag = 0;
  for (std::size_t tag : tags) max_tag = std::max(max_tag, tag);
  std::vector<int> slot(max_tag + 1, -1);
  std::vector<Vec3> x;
  for (std::size_t i = 0; i < tags.size(); ++i) {
    if (slot[tags[i]] >= 0) continue;  // a node is listed once per entity it bounds
    slot[tags[i]] = int(x.size());
    x.emplace_back(coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]);
  }
  std::vector<std::array<int, 4>> tets(tet_tags.size());
  for (std::size_t k = 0; k < tets.size(); ++k)
    for (int j = 0; j < 4; ++j) tets[k][j] = slot[tet_nodes[4 * k + j]];
  t.vertices = x.size();
  measure_quality(x, tets, t);
  gmsh::finalize();
  return t;
}
#endif

/// The FEM backend's surface after initialize (the input inverted about its default injection point and refined
/// towards its exact image, docs/fem.md "One step") and the edge scale its tets are sized by: the normalized
/// edge of the input itself, as initialize takes it.
struct FirstSurface {
  SurfaceMesh surface;
  double edge_scale = 0.0;
};

FirstSurface first_surface(const std::string& input) {
  SurfaceMesh mesh = input == "builtin" ? make_default_shape() : read_mesh(input);
  validate(mesh);
  const SurfaceMesh inverted = to_inverted(mesh, make_frame(mesh, default_injection_point(mesh)));
  const std::unique_ptr<FlowBackend> fem = make_fem_backend();
  Interrupter never;
  fem->initialize(inverted, never);
  // A coarse input is remeshed first and sized by that remesh's edges, which the backend keeps to itself.
  if (fem->stats().counts.count("initial_remeshed_faces")) {
    throw UsageError(input + ": the FEM remeshes this coarse input at the start; give a finer one");
  }
  return {fem->free_surface(), mean_edge_length(invert_mesh(inverted))};
}

int run(int argc, char** argv) {
  CLI::App app{"Times tet generation on the FEM backend's first inverted surface of each input"};
  std::vector<std::string> inputs{"builtin"};
  std::string surfaces;
  app.add_option("inputs", inputs, "Mesh files ('builtin': the embedded default shape)")
      ->capture_default_str();
  app.add_option("--write-surface", surfaces, "Also write each first surface as OFF into this folder");
  CLI11_PARSE(app, argc, argv);
  std::printf("| input | surface faces | mesher | time s | vertices | tets | flat tets (q < 0.01) | min q "
              "|\n");
  std::printf("| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: |\n");
  for (const std::string& input : inputs) {
    const FirstSurface first = first_surface(input);
    const SurfaceMesh& surface = first.surface;
    const std::string name = std::filesystem::path(input).stem().string();
    if (!surfaces.empty()) write_mesh(std::filesystem::path(surfaces) / (name + ".off"), surface);
    std::vector<Timing> rows;
    // The backend's own parameters (FemOptions' defaults), then coarser facet and cell criteria.
    const auto variant = [&](double facet_size, double facet_distance, double cell_size) {
      FemOptions o;
      o.tet_facet_size = facet_size;
      o.tet_facet_distance = facet_distance;
      o.tet_cell_size = cell_size;
      char label[96];
      std::snprintf(label, sizeof label, "Mesh_3, facet size %g, distance %g, cell size %g", facet_size,
                    facet_distance, cell_size);
      rows.push_back(mesh3(surface, detail::tet_meshing_params(o, surface, first.edge_scale), label));
    };
    const FemOptions defaults;
    variant(defaults.tet_facet_size, defaults.tet_facet_distance, defaults.tet_cell_size);
    variant(1.5, 0.15, 0.0);
    variant(1.5, 0.2, 0.0);
    variant(2.0, 0.2, 0.0);
    variant(1.0, 0.1, 4.0);
#ifdef FOLIATE_HAVE_GMSH
    rows.push_back(hxt(surface, false));
    rows.push_back(hxt(surface, true));
#endif
    for (const Timing& t : rows) {
      std::printf("| %s | %zu | %s | %.2f | %zu | %zu | %zu | %.2g |\n", name.c_str(), surface.faces.size(),
                  t.mesher.c_str(), t.seconds, t.vertices, t.tets, t.flat, t.min_quality);
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace
}  // namespace foliate

int main(int argc, char** argv) {
  try {
    return foliate::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "foliate_tet_meshers: %s\n", e.what());
    return 70;
  }
}
