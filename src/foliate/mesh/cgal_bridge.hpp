#pragma once
// The one conversion between SurfaceMesh and CGAL's Surface_mesh (Epick). Every translation unit that calls
// CGAL on a surface includes it (remesh, nesting checks, self-intersections, leaf containment, tet meshing,
// surgery). It includes CGAL headers, so no header of the library includes it: only .cpp files do.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <string>
#include <vector>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

using CgalKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<CgalKernel::Point_3>;

/// `mesh` with the same vertex and face indices. Throws InvalidInput "<what>: face F cannot be added (the
/// mesh is not an oriented 2-manifold)" when a face cannot join the halfedge structure.
CgalMesh to_cgal_mesh(const SurfaceMesh& mesh, const std::string& what);

/// The same for a subset of a mesh's faces over all of its vertices (indices kept).
CgalMesh to_cgal_mesh(const std::vector<Vec3>& vertices, const std::vector<Face>& faces, const std::string& what);

/// The live vertices and faces of `mesh`, renumbered in order. Throws SolverError "<what>: a face is not a
/// triangle" for a polygon.
SurfaceMesh from_cgal_mesh(const CgalMesh& mesh, const std::string& what);

}  // namespace foliate
