#pragma once
// The zero set of the piecewise-linear interpolant of
// lattice samples on the Freudenthal (Kuhn) tetrahedralization of the integer lattice. Unlike dual
// contouring (OpenVDB's volumeToMesh places one vertex per voxel at an average of edge crossings), this
// surface is exactly the zero set of one continuous function, so two fields ordered strictly at every
// lattice point (psi < phi) give disjoint surfaces, the one of psi outside the one of phi: consecutive
// leaves cannot cross through the extraction (docs/levelset.md, Extraction). The level-set backend extracts its
// fronts with it, and shapes.hpp meshes implicit solids.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

/// The surface {f = 0} of the lattice samples `value(i, j, k)` over the unit cubes whose minimum corners are
/// `cubes`, in world coordinates `h * (i, j, k)`; a sample counts as inside when it is negative. Every cube
/// where f changes sign must be listed (others are skipped cheaply), or the surface has holes. Triangles
/// are oriented with the inside (f < 0) behind them; vertices on a shared lattice edge are shared, so the
/// surface is closed and manifold wherever the listed cubes cover its sign changes.
SurfaceMesh marching_tetrahedra(const std::vector<std::array<int, 3>>& cubes,
                                const std::function<float(int, int, int)>& value, double h);

/// The piecewise-linear interpolant whose zero set marching_tetrahedra() extracts, at `x` in lattice
/// coordinates: linear on each Kuhn tetrahedron, equal to the samples at lattice points. The level-set
/// backend compares a front with its predecessor on another grid through it.
double kuhn_interpolate(const std::function<float(int, int, int)>& value, const Vec3& x);

/// The pieces of the triangle `t` (lattice coordinates) cut out by the Kuhn tetrahedra of the unit cubes it
/// meets: visit(corners, polygon) for each piece of positive extent, `corners` the tetrahedron's four lattice
/// points and `polygon` the piece's vertices. kuhn_interpolate() is linear on a piece, so its extremes over
/// the triangle are among these vertices: an exact test of a front against a flat face, where samples of the
/// face can miss a rise of the interpolant between them.
void for_each_kuhn_piece(const std::array<Vec3, 3>& t,
                         const std::function<void(const std::array<std::array<int, 3>, 4>& corners,
                                                  const std::vector<Vec3>& polygon)>& visit);

/// The barycentric coordinates of `x` (lattice coordinates) in the Kuhn tetrahedron `corners`, listed as
/// for_each_kuhn_piece() visits them (the path that raises one coordinate a step): the weights of the
/// corners' samples in kuhn_interpolate() at x.
std::array<double, 4> kuhn_barycentric(const std::array<std::array<int, 3>, 4>& corners, const Vec3& x);

/// The 14 lattice neighbours of a point in the Kuhn triangulation (the points it shares a tetrahedron edge
/// with): kuhn_neighbour(k) for k < 7 is the k+1-th vector of {0, 1}^3 by bit mask (bit 0 = x), and for
/// k >= 7 the negative of kuhn_neighbour(k - 7).
std::array<int, 3> kuhn_neighbour(int k);

/// The number of connected pieces the neighbours in `mask` (bit k: kuhn_neighbour(k)) form in the link of
/// the point, the triangulated sphere of its 14 neighbours in which two are joined when they share a
/// tetrahedron edge. Changing the sign of a point's sample keeps the topology of the extracted surface when
/// both its negative and its non-negative neighbours form one piece; when the neighbours of its new sign form
/// two or more pieces, the change joins them through the point.
int kuhn_link_components(std::uint16_t mask);

}  // namespace foliate
