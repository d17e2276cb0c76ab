#pragma once
// Conversion between SurfaceMesh and CGAL's Surface_mesh (Epick), for the translation units that call CGAL's
// Polygon_mesh_processing (remesh, nesting checks, self-intersections, leaf containment). Internal: it
// includes CGAL headers, so only those translation units include it.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <string>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate::detail {

using CgalKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<CgalKernel::Point_3>;

/// `mesh` with the same vertex and face indices. Throws InvalidInput "<what>: face F cannot be added (the
/// mesh is not an oriented 2-manifold)" when a face cannot join the halfedge structure.
CgalMesh to_cgal_mesh(const SurfaceMesh& mesh, const std::string& what);

/// The live vertices and faces of `mesh`, renumbered in order. Throws SolverError "<what>: a face is not a
/// triangle" for a polygon.
SurfaceMesh from_cgal_mesh(const CgalMesh& mesh, const std::string& what);

}  // namespace foliate::detail
