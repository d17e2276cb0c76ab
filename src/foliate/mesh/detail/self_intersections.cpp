#include "foliate/mesh/detail/self_intersections.hpp"

#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include <boost/iterator/function_output_iterator.hpp>

#include <algorithm>

#include "foliate/mesh/cgal_bridge.hpp"
#include "foliate/mesh/detail/polling_point_map.hpp"

namespace foliate::detail {

SelfIntersections find_self_intersections(const SurfaceMesh& mesh, Interrupter* interrupter) {
  using Mesh = CgalMesh;
  const Mesh sm = to_cgal_mesh(mesh, "self-intersection test");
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
  PointReadPoll poll{interrupter, "self-intersection test"};
  CGAL::Polygon_mesh_processing::self_intersections(
      sm, boost::make_function_output_iterator(count),
      CGAL::parameters::vertex_point_map(PollingPointMap(sm, poll)));
  return result;
}

std::vector<int> self_intersecting_faces(const SurfaceMesh& mesh, long max_pairs, Interrupter* interrupter) {
  using Mesh = CgalMesh;
  const Mesh sm = to_cgal_mesh(mesh, "self-intersection test");
  std::vector<int> faces;
  long pairs = 0;
  auto collect = [&](const std::pair<Mesh::Face_index, Mesh::Face_index>& pair) {
    if (pair.first == pair.second || pairs >= max_pairs) return;
    ++pairs;
    faces.push_back(int(pair.first));
    faces.push_back(int(pair.second));
  };
  PointReadPoll poll{interrupter, "self-intersection test"};
  CGAL::Polygon_mesh_processing::self_intersections(
      sm, boost::make_function_output_iterator(collect),
      CGAL::parameters::vertex_point_map(PollingPointMap(sm, poll)));
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  return faces;
}

}  // namespace foliate::detail
