#pragma once
// Internal to src/foliate/levelset (OpenVDB types allowed): the pieces the backend shares with
// benchmarks/solver_comparison.cpp and the offset baseline (baseline/). Included by no public header.
#include <openvdb/openvdb.h>
#include <openvdb/util/NullInterrupter.h>

#include <array>
#include <vector>

#include "foliate/core/progress.hpp"
#include "foliate/levelset/potential_solver.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate::detail {

/// Forwards OpenVDB's interrupter calls to a foliate::Interrupter so OpenVDB tools stop too. The tools
/// only return early; callers check the interrupter afterwards and throw Interrupted.
class VdbInterrupter : public openvdb::util::NullInterrupter {
 public:
  explicit VdbInterrupter(Interrupter& interrupter) : interrupter_(interrupter) {}
  void start(const char* name = nullptr) override { interrupter_.start(name ? name : "openvdb"); }
  void end() override { interrupter_.end(); }
  bool wasInterrupted(int percent = -1) override { return interrupter_.wasInterrupted(percent); }

 private:
  Interrupter& interrupter_;
};

/// The closed `mesh` as a narrow-band signed distance grid (negative inside) with voxel size `voxel_size`,
/// `exterior` voxels wide outside and `interior` inside; voxel centres sit at integer index times voxel_size.
openvdb::FloatGrid::Ptr mesh_to_sdf(const SurfaceMesh& mesh, double voxel_size, double exterior, double interior,
                                    VdbInterrupter& interrupter);

/// `tools::volumeToMesh` of `grid` at `iso` with `adaptivity`, quads split in two, oriented outward (it orients
/// every polygon the same way).
SurfaceMesh volume_to_mesh(const openvdb::FloatGrid& grid, double iso, double adaptivity);

/// A box face of the original-coordinates domain where the far field enters as the Robin condition
/// du/dn + kappa u = f (kappa = x.n / |x|^2, exact for a point charge at the source): the unknown `cell`'s
/// ghost across `direction` (kAxisOffsets index); f adds f * weight to the rhs.
struct RobinFace {
  std::size_t cell = 0;
  int direction = 0;
  double weight = 0.0;
};

/// A dense copy of a level-set grid over its active bounding box plus a margin, and the Dirichlet
/// problem of the harmonic unknown. `sign` = +1: the inverted domain (unknowns phi < 0), the unknown g for
/// unit injection, g = -G = 1/(4 pi |x|) at the interface (method notes, section 2). `sign` = -1: original
/// coordinates (unknowns phi > 0, outside the leaf), the capacitary potential u = 1 on the leaf, and
/// Robin faces on the box's outer layer for the far field (method notes, section 8).
struct DenseDomain {
  openvdb::Coord origin;  ///< VDB index of box cell (0, 0, 0)
  double h = 1.0;         ///< voxel size
  int sign = 1;
  std::vector<float> phi; ///< the level set, every box cell (background values off the band)
  DirichletProblem problem;
  std::vector<RobinFace> robin;
  /// rhs without the Robin data f (sign -1), so that f can be replaced without a rebuild.
  std::vector<double> base_rhs;

  const std::array<int, 3>& dims() const { return problem.dims; }
  /// World position of the box point with local (continuous) coordinates q.
  Vec3 world(const Vec3& q) const {
    return h * Vec3(q.x() + origin.x(), q.y() + origin.y(), q.z() + origin.z());
  }
};

/// Interface fraction theta = phi_i / (phi_i - phi_n) of the way from an interior cell to its neighbour.
inline double interface_fraction(float phi_inside, float phi_outside, double theta_min) {
  const double theta = double(phi_inside) / (double(phi_inside) - double(phi_outside));
  return theta < theta_min ? theta_min : (theta > 1.0 ? 1.0 : theta);
}

/// -G for unit Q: the Dirichlet value of g (Phi = Q (G + g) vanishes on the free surface).
inline double unit_boundary_value(const Vec3& x) { return 1.0 / (4.0 * M_PI * x.norm()); }

/// The Dirichlet value at an interface point of a domain with this sign: -G (inverted) or 1 (original).
inline double boundary_value(int sign, const Vec3& x) { return sign > 0 ? unit_boundary_value(x) : 1.0; }

/// The six axis directions, as offsets.
constexpr int kAxisOffsets[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};

/// Builds the dense domain of `phi` into `d`, reusing its memory: cells with sign * phi < 0 are the unknowns;
/// the box is the active bounding box plus `margin` cells. With `lattice` > 1 the box's cells are every
/// lattice-th lattice point of phi (voxel size lattice times phi's).
void make_dense_domain(const openvdb::FloatGrid& phi, double theta_min, int sign, int margin, DenseDomain& d,
                       int lattice = 1);

inline DenseDomain make_dense_domain(const openvdb::FloatGrid& phi, double theta_min, int sign = 1, int margin = 2) {
  DenseDomain d;
  make_dense_domain(phi, theta_min, sign, margin, d);
  return d;
}

}  // namespace foliate::detail
