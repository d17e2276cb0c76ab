#pragma once
// A vertex point map that polls an interrupter. CGAL 5.5's self-intersection tests and isotropic remeshing
// take no visitor, but read every point through the vertex point map they are given, so polling there lets a
// signal stop them within the second: foliate::Interrupted unwinds out of CGAL, and the caller drops the mesh.
// Includes CGAL (through cgal_bridge.hpp): for .cpp files only. Internal.
#include <boost/property_map/property_map.hpp>

#include "foliate/core/errors.hpp"
#include "foliate/core/progress.hpp"
#include "foliate/mesh/cgal_bridge.hpp"

namespace foliate::detail {

/// The count of point reads between two polls, shared by the copies CGAL makes of the map.
struct PointReadPoll {
  Interrupter* interrupter = nullptr;  ///< nullptr: never polls
  const char* where = "";
  unsigned long reads = 0;
  /// 4096 reads take well under a millisecond of CGAL's work (one exact triangle test reads 6 points).
  void tick() {
    if (interrupter != nullptr && (++reads & 4095u) == 0) check_interrupt(*interrupter, where);
  }
};

/// `mesh.points()`, with `poll->tick()` on every read and write.
class PollingPointMap {
 public:
  using key_type = CgalMesh::Vertex_index;
  using value_type = CgalKernel::Point_3;
  using reference = value_type&;
  using category = boost::lvalue_property_map_tag;

  PollingPointMap(const CgalMesh& mesh, PointReadPoll& poll) : points_(mesh.points()), poll_(&poll) {}

  reference operator[](key_type v) const {
    poll_->tick();
    return points_[v];
  }
  friend reference get(const PollingPointMap& m, key_type v) { return m[v]; }
  friend void put(const PollingPointMap& m, key_type v, const value_type& p) { m[v] = p; }

 private:
  CgalMesh::Property_map<key_type, value_type> points_;
  PointReadPoll* poll_;
};

}  // namespace foliate::detail
