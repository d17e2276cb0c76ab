#include "foliate/remesh/remesh.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>

#include <cmath>
#include <string>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

void check_options(const RemeshOptions& o) {
  if (!(o.target_edge_length > 0) || !std::isfinite(o.target_edge_length)) {
    throw UsageError("remesh: the target edge length must be positive and finite");
  }
  if (o.iterations < 1) throw UsageError("remesh: iterations must be at least 1");
  if (!(o.feature_angle_deg >= 0 && o.feature_angle_deg < 180)) {
    throw UsageError("remesh: the feature angle must lie in [0, 180) degrees");
  }
  if (o.max_faces < 1) throw UsageError("remesh: max_faces must be at least 1");
}

Mesh to_cgal(const SurfaceMesh& mesh) {
  if (mesh.faces.empty()) throw InvalidInput("remesh: the mesh has no faces");
  Mesh sm;
  sm.reserve(Mesh::size_type(mesh.vertices.size()), Mesh::size_type(3 * mesh.faces.size() / 2),
             Mesh::size_type(mesh.faces.size()));
  for (const Vec3& p : mesh.vertices) {
    if (!p.allFinite()) throw InvalidInput("remesh: the mesh has a non-finite vertex");
    sm.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z()));
  }
  const int n = int(mesh.vertices.size());
  for (const Face& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      if (f[k] < 0 || f[k] >= n) throw InvalidInput("remesh: a face refers to a missing vertex");
    }
    const auto face = sm.add_face(Mesh::Vertex_index(f[0]), Mesh::Vertex_index(f[1]), Mesh::Vertex_index(f[2]));
    if (face == Mesh::null_face()) {
      throw InvalidInput("remesh: the mesh is not an oriented 2-manifold (a face could not be added)");
    }
  }
  if (!CGAL::is_closed(sm)) throw InvalidInput("remesh: the mesh is not closed");
  return sm;
}

SurfaceMesh from_cgal(const Mesh& sm) {
  SurfaceMesh out;
  out.vertices.reserve(sm.number_of_vertices());
  std::vector<int> index(sm.num_vertices(), -1);
  for (const auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    index[v.idx()] = int(out.vertices.size());
    out.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  out.faces.reserve(sm.number_of_faces());
  for (const auto f : sm.faces()) {
    Face face;
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (k == 3) throw SolverError("remesh: the remesher returned a non-triangular face");
      face[k++] = index[v.idx()];
    }
    if (k != 3) throw SolverError("remesh: the remesher returned a non-triangular face");
    out.faces.push_back(face);
  }
  return out;
}

}  // namespace

SurfaceMesh isotropic_remesh(const SurfaceMesh& mesh, const RemeshOptions& options) {
  check_options(options);
  Mesh sm = to_cgal(mesh);

  // Equilateral triangles of edge L have area sqrt(3)/4 L^2: estimate the face count before any work.
  const double area = surface_area(mesh);
  const double expected_faces =
      4.0 * area / (std::sqrt(3.0) * options.target_edge_length * options.target_edge_length);
  if (!std::isfinite(area) || expected_faces > double(options.max_faces)) {
    throw UsageError("remesh: target edge length " + std::to_string(options.target_edge_length) +
                     " would create about " + std::to_string(expected_faces) + " faces (limit " +
                     std::to_string(options.max_faces) + ")");
  }

  auto constrained = sm.add_property_map<Mesh::Edge_index, bool>("e:foliate_feature", false).first;
  if (options.feature_angle_deg > 0) PMP::detect_sharp_edges(sm, options.feature_angle_deg, constrained);
  PMP::isotropic_remeshing(faces(sm), options.target_edge_length, sm,
                           CGAL::parameters::number_of_iterations(options.iterations)
                               .protect_constraints(options.protect_constraints)
                               .edge_is_constrained_map(constrained));
  sm.collect_garbage();

  if (sm.number_of_faces() == 0 || !CGAL::is_closed(sm)) {
    throw SolverError("remesh: the remesher returned an empty or open mesh");
  }
  SurfaceMesh out = from_cgal(sm);
  for (const Vec3& p : out.vertices) {
    if (!p.allFinite()) throw SolverError("remesh: the remesher returned a non-finite vertex");
  }
  return out;
}

}  // namespace foliate
