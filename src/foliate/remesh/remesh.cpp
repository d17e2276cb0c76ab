#include "foliate/remesh/remesh.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Simple_cartesian.h>

#include <cmath>
#include <string>
#include <vector>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/cgal_bridge.hpp"
#include "foliate/mesh/detail/polling_point_map.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate {
namespace {

using Kernel = CgalKernel;
using Mesh = CgalMesh;
namespace PMP = CGAL::Polygon_mesh_processing;

void check_options(const RemeshOptions& o) {
  if (!(o.target_edge_length > 0) || !std::isfinite(o.target_edge_length)) {
    throw UsageError("remesh: the target edge length must be positive and finite");
  }
  if (o.iterations < 1) throw UsageError("remesh: iterations must be at least 1");
  if (!(o.feature_angle_deg >= 0 && o.feature_angle_deg < 180)) {
    throw UsageError("remesh: the feature angle must lie in [0, 180) degrees");
  }
  if (o.smooth && o.feature_angle_deg > 0) {
    throw UsageError("remesh: the smooth lift would round the feature edges; use one or the other");
  }
  if (o.max_faces < 1) throw UsageError("remesh: max_faces must be at least 1");
}

Mesh to_cgal(const SurfaceMesh& mesh) {
  if (mesh.faces.empty()) throw InvalidInput("remesh: the mesh has no faces");
  for (const Vec3& p : mesh.vertices) {
    if (!p.allFinite()) throw InvalidInput("remesh: the mesh has a non-finite vertex");
  }
  const int n = int(mesh.vertices.size());
  for (const Face& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      if (f[k] < 0 || f[k] >= n) throw InvalidInput("remesh: a face refers to a missing vertex");
    }
  }
  Mesh sm = to_cgal_mesh(mesh, "remesh");
  if (!CGAL::is_closed(sm)) throw InvalidInput("remesh: the mesh is not closed");
  return sm;
}

/// Moves every point of `points`, which lie on the faces of `input`, onto the smooth surface through input's
/// vertices (phong_point) above its closest point.
void lift_to_smooth(const SurfaceMesh& input, std::vector<Vec3>& points) {
  using K = CGAL::Simple_cartesian<double>;
  using Iterator = std::vector<K::Triangle_3>::const_iterator;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_triangle_primitive<K, Iterator>>>;
  const auto point = [](const Vec3& p) { return K::Point_3(p.x(), p.y(), p.z()); };
  std::vector<K::Triangle_3> triangles;
  triangles.reserve(input.faces.size());
  for (const Face& f : input.faces) {
    triangles.emplace_back(point(input.vertices[f[0]]), point(input.vertices[f[1]]),
                           point(input.vertices[f[2]]));
  }
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();
  const std::vector<Vec3> n = max_vertex_normals(input);
  for (Vec3& q : points) {
    const auto nearest = tree.closest_point_and_primitive(point(q)).second;
    const Face& f = input.faces[std::size_t(nearest - triangles.begin())];
    Vec3 w;
    closest_point_on_triangle(q, input.vertices[f[0]], input.vertices[f[1]], input.vertices[f[2]], &w);
    q = phong_point(input, n, f, w);
  }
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
  detail::PointReadPoll poll{options.interrupter, "remeshing"};
  PMP::isotropic_remeshing(faces(sm), options.target_edge_length, sm,
                           CGAL::parameters::number_of_iterations(options.iterations)
                               .protect_constraints(options.protect_constraints)
                               .edge_is_constrained_map(constrained)
                               .vertex_point_map(detail::PollingPointMap(sm, poll)));
  sm.collect_garbage();

  if (sm.number_of_faces() == 0 || !CGAL::is_closed(sm)) {
    throw SolverError("remesh: the remesher returned an empty or open mesh");
  }
  SurfaceMesh out = from_cgal_mesh(sm, "remesh");
  if (options.smooth) lift_to_smooth(mesh, out.vertices);
  for (const Vec3& p : out.vertices) {
    if (!p.allFinite()) throw SolverError("remesh: the remesher returned a non-finite vertex");
  }
  return out;
}

}  // namespace foliate
