#include "foliate/mesh/detail/self_intersections.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <boost/iterator/function_output_iterator.hpp>

#include "foliate/core/errors.hpp"

namespace foliate::detail {

SelfIntersections find_self_intersections(const SurfaceMesh& mesh) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
  Mesh sm;
  sm.reserve(Mesh::size_type(mesh.vertices.size()), Mesh::size_type(3 * mesh.faces.size() / 2),
             Mesh::size_type(mesh.faces.size()));
  std::vector<Mesh::Vertex_index> vs;
  vs.reserve(mesh.vertices.size());
  for (const Vec3& p : mesh.vertices) vs.push_back(sm.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z())));
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    const Face& f = mesh.faces[i];
    if (sm.add_face(vs[f[0]], vs[f[1]], vs[f[2]]) == Mesh::null_face()) {
      throw InvalidInput("face " + std::to_string(i) + " cannot be added to a manifold halfedge mesh");
    }
  }
  SelfIntersections result;
  // Count through an output functor: a badly broken mesh can have millions of pairs, never store them.
  auto count = [&](const std::pair<Mesh::Face_index, Mesh::Face_index>& pair) {
    // CGAL reports an exactly degenerate face f as the pair (f, f); validate() counts and reports those
    // by area itself.
    if (pair.first == pair.second) return;
    if (result.pairs++ == 0) {
      result.example_first = int(pair.first);
      result.example_second = int(pair.second);
    }
  };
  CGAL::Polygon_mesh_processing::self_intersections(sm, boost::make_function_output_iterator(count));
  return result;
}

}  // namespace foliate::detail
