#include "foliate/remesh/remesh.hpp"

#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>

#include <cmath>
#include <string>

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
  for (const Vec3& p : out.vertices) {
    if (!p.allFinite()) throw SolverError("remesh: the remesher returned a non-finite vertex");
  }
  return out;
}

}  // namespace foliate
