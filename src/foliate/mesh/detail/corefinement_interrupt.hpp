#pragma once
// A CGAL corefinement visitor that polls an interrupter: CGAL offers no other way to stop a corefinement or an
// autorefinement. Its progress callbacks throw foliate::Interrupted, and the half-built meshes are dropped.
// For the translation units that include CGAL's corefinement anyway (leaf containment, --repair). Internal.
#include <CGAL/Polygon_mesh_processing/corefinement.h>

#include "foliate/core/errors.hpp"
#include "foliate/core/progress.hpp"

namespace foliate::detail {

/// CGAL copies the visitor by value, so it holds the interrupter and the stage's name by pointer.
template <class Mesh>
struct InterruptingVisitor : CGAL::Polygon_mesh_processing::Corefinement::Default_visitor<Mesh> {
  InterruptingVisitor(Interrupter& interrupter, const char* where) : interrupter(&interrupter), where(where) {}
  Interrupter* interrupter;
  const char* where;
  void poll() const { check_interrupt(*interrupter, where); }
  void progress_filtering_intersections(double) const { poll(); }
  void triangulating_faces_step() const { poll(); }
  void intersection_of_coplanar_faces_step() const { poll(); }
  void edge_face_intersections_step() const { poll(); }
  void start_building_output() const { poll(); }
};

}  // namespace foliate::detail
