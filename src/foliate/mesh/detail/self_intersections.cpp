#include "foliate/mesh/detail/self_intersections.hpp"

#include <CGAL/Polygon_mesh_processing/self_intersections.h>

#include <boost/iterator/function_output_iterator.hpp>

#include <algorithm>

#include "foliate/mesh/cgal_bridge.hpp"
#include "foliate/mesh/detail/polling_point_map.hpp"

namespace foliate::detail {
namespace {

/// Calls `on_pair(a, b)` for every intersecting pair of distinct faces, through an output functor: a badly
/// broken mesh can have millions of pairs, never store them. CGAL reports an exactly degenerate face f as the
/// pair (f, f); validate() counts and reports those by area itself.
template <class OnPair>
void for_each_intersecting_pair(const SurfaceMesh& mesh, Interrupter* interrupter, OnPair on_pair) {
  const CgalMesh sm = to_cgal_mesh(mesh, "self-intersection test");
  auto report = [&](const std::pair<CgalMesh::Face_index, CgalMesh::Face_index>& pair) {
    if (pair.first != pair.second) on_pair(int(pair.first), int(pair.second));
  };
  PointReadPoll poll{interrupter, "self-intersection test"};
  CGAL::Polygon_mesh_processing::self_intersections(sm, boost::make_function_output_iterator(report),
                                                    CGAL::parameters::vertex_point_map(PollingPointMap(sm, poll)));
}

}  // namespace

SelfIntersections find_self_intersections(const SurfaceMesh& mesh, Interrupter* interrupter) {
  SelfIntersections result;
  for_each_intersecting_pair(mesh, interrupter, [&](int a, int b) {
    if (result.pairs++ == 0) {
      result.example_first = a;
      result.example_second = b;
    }
  });
  return result;
}

std::vector<int> self_intersecting_faces(const SurfaceMesh& mesh, long max_pairs, Interrupter* interrupter) {
  std::vector<int> faces;
  long pairs = 0;
  for_each_intersecting_pair(mesh, interrupter, [&](int a, int b) {
    if (pairs >= max_pairs) return;
    ++pairs;
    faces.push_back(a);
    faces.push_back(b);
  });
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  return faces;
}

}  // namespace foliate::detail
