#include "foliate/levelset/levelset_backend.hpp"

#include <openvdb/io/Stream.h>
#include <openvdb/math/Operators.h>
#include <openvdb/tools/FastSweeping.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetAdvect.h>
#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VelocityFields.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <unordered_map>

#include "foliate/core/errors.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/levelset/detail/domain.hpp"
#include "foliate/mesh/marching_tetrahedra.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate {
namespace detail {

openvdb::FloatGrid::Ptr mesh_to_sdf(const SurfaceMesh& mesh, double voxel_size, double exterior, double interior,
                                    VdbInterrupter& interrupter) {
  std::vector<openvdb::Vec3s> points;
  points.reserve(mesh.vertices.size());
  for (const Vec3& v : mesh.vertices) points.emplace_back(float(v.x()), float(v.y()), float(v.z()));
  std::vector<openvdb::Vec3I> triangles;
  triangles.reserve(mesh.faces.size());
  for (const Face& f : mesh.faces) triangles.emplace_back(f[0], f[1], f[2]);
  const openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(voxel_size);
  openvdb::FloatGrid::Ptr grid = openvdb::tools::meshToSignedDistanceField<openvdb::FloatGrid>(
      interrupter, *xform, points, triangles, {}, float(exterior), float(interior));
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  return grid;
}

SurfaceMesh volume_to_mesh(const openvdb::FloatGrid& grid, double iso, double adaptivity) {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(grid, points, triangles, quads, iso, adaptivity);
  SurfaceMesh m;
  m.vertices.reserve(points.size());
  for (const auto& p : points) m.vertices.emplace_back(p[0], p[1], p[2]);
  m.faces.reserve(triangles.size() + 2 * quads.size());
  for (const auto& t : triangles) m.faces.push_back({int(t[0]), int(t[1]), int(t[2])});
  for (const auto& q : quads) {
    m.faces.push_back({int(q[0]), int(q[1]), int(q[2])});
    m.faces.push_back({int(q[0]), int(q[2]), int(q[3])});
  }
  if (enclosed_volume(m) < 0) flip_orientation(m);
  return m;
}

void make_dense_domain(const openvdb::FloatGrid& phi, double theta_min, int sign, int margin, DenseDomain& d,
                       int lattice) {
  d.h = lattice * phi.voxelSize()[0];
  d.sign = sign;
  // At least two cells of margin beyond the active band: the unknowns never touch the box's outer layer,
  // and the ghost layer (one cell outside the interface) stays inside the box.
  const openvdb::CoordBBox fine = phi.evalActiveVoxelBoundingBox();
  const auto coarse = [&](const openvdb::Coord& c, bool up) {
    openvdb::Coord r;
    for (int k = 0; k < 3; ++k) {
      const double q = double(c[k]) / lattice;
      r[k] = int(up ? std::ceil(q) : std::floor(q));
    }
    return r;
  };
  const openvdb::CoordBBox bbox(coarse(fine.min(), false), coarse(fine.max(), true));
  d.origin = bbox.min() - openvdb::Coord(margin);
  const openvdb::Coord extent = bbox.dim() + openvdb::Coord(2 * margin);
  d.problem.reset({extent.x(), extent.y(), extent.z()});
  const auto& dims = d.problem.dims;
  d.phi.resize(d.problem.size());
  d.robin.clear();
  tbb::parallel_for(tbb::blocked_range<int>(0, dims[2]), [&](const tbb::blocked_range<int>& r) {
    openvdb::FloatGrid::ConstAccessor acc = phi.getConstAccessor();
    for (int z = r.begin(); z != r.end(); ++z)
      for (int y = 0; y < dims[1]; ++y)
        for (int x = 0; x < dims[0]; ++x)
          d.phi[d.problem.cell(x, y, z)] = float(sign) * acc.getValue(openvdb::Coord(
                                               (d.origin.x() + x) * lattice, (d.origin.y() + y) * lattice,
                                               (d.origin.z() + z) * lattice));
  });
  const std::size_t stride[3] = {1, std::size_t(dims[0]), std::size_t(dims[0]) * dims[1]};
  const auto outer = [&](int x, int y, int z) {
    return x == 0 || y == 0 || z == 0 || x == dims[0] - 1 || y == dims[1] - 1 || z == dims[2] - 1;
  };
  for (int z = 1; z < dims[2] - 1; ++z)
    for (int y = 1; y < dims[1] - 1; ++y)
      for (int x = 1; x < dims[0] - 1; ++x) {
        const std::size_t i = d.problem.cell(x, y, z);
        const float pi = d.phi[i];
        if (!(pi < 0.f)) continue;
        double diag = 0.0, rhs = 0.0;
        for (int k = 0; k < 6; ++k) {
          const int axis = k / 2;
          const std::size_t j = (k & 1) ? i + stride[axis] : i - stride[axis];
          const int* o = kAxisOffsets[k];
          if (d.phi[j] < 0.f) {
            if (!outer(x + o[0], y + o[1], z + o[2])) {
              diag += 1.0;
              continue;
            }
            // Original coordinates: the far field across the box face, as the Robin condition
            // du/dn + kappa u = f at the face midpoint; the ghost value u_g = c u_i + f w with
            // c = (1 - h kappa / 2) / (1 + h kappa / 2) adds 1 - c to the diagonal (symmetric).
            RobinFace face;
            face.cell = i;
            face.direction = k;
            const Vec3 at = d.world(Vec3(x + 0.5 * o[0], y + 0.5 * o[1], z + 0.5 * o[2]));
            const double kappa = at.dot(Vec3(o[0], o[1], o[2])) / at.squaredNorm();
            const double c = (1.0 - 0.5 * d.h * kappa) / (1.0 + 0.5 * d.h * kappa);
            face.weight = d.h / (1.0 + 0.5 * d.h * kappa);
            diag += 1.0 - c;
            d.robin.push_back(face);
            continue;
          }
          // Method notes, section 6: a Dirichlet value at fraction theta of the way to the neighbour adds
          // 1/theta to the diagonal and g_b/theta to the right-hand side (symmetric, second order).
          const double theta = interface_fraction(pi, d.phi[j], theta_min);
          const Vec3 q(x + theta * o[0], y + theta * o[1], z + theta * o[2]);
          diag += 1.0 / theta;
          rhs += boundary_value(sign, d.world(q)) / theta;
        }
        d.problem.diagonal[i] = float(diag);
        d.problem.rhs[i] = rhs;
      }
  d.problem.open_boundary = sign < 0;
  if (sign < 0) d.base_rhs = d.problem.rhs;
}

}  // namespace detail

namespace {

using openvdb::Coord;
using openvdb::FloatGrid;
using openvdb::Vec3SGrid;
using detail::DenseDomain;
using detail::VdbInterrupter;

// g for unit Q on the unknowns, extended one cell across the interface by linear extrapolation through the
// interface value, so trilinear samples within a voxel of the interface see only defined values.
struct HarmonicPart {
  std::vector<double> g;
  std::vector<unsigned char> defined;
};

// Writes the ghost values into part.g in place (its unknowns' values are kept) and marks them defined.
void extend_across_interface(const DenseDomain& d, double theta_min, HarmonicPart& part) {
  std::vector<double>& g = part.g;
  part.defined.resize(g.size());
  const auto& dims = d.dims();
  const std::size_t stride[3] = {1, std::size_t(dims[0]), std::size_t(dims[0]) * dims[1]};
  for (std::size_t i = 0; i < g.size(); ++i) part.defined[i] = d.problem.diagonal[i] > 0;
  // Each ghost cell reads only unknowns, so the planes are independent.
  tbb::parallel_for(1, dims[2] - 1, [&](int z) {
    for (int y = 1; y < dims[1] - 1; ++y)
      for (int x = 1; x < dims[0] - 1; ++x) {
        const std::size_t i = d.problem.cell(x, y, z);
        if (d.problem.diagonal[i] > 0) continue;
        double sum = 0.0;
        int count = 0;
        for (int k = 0; k < 6; ++k) {
          const int axis = k / 2;
          const std::size_t j = (k & 1) ? i + stride[axis] : i - stride[axis];
          if (!(d.problem.diagonal[j] > 0)) continue;
          // The interior neighbour j, the interface at fraction theta from j towards i, this cell at 1.
          const double theta = detail::interface_fraction(d.phi[j], d.phi[i], theta_min);
          const double f = 1.0 - theta;
          const Vec3 qb(x + f * detail::kAxisOffsets[k][0], y + f * detail::kAxisOffsets[k][1],
                        z + f * detail::kAxisOffsets[k][2]);
          const double gb = detail::boundary_value(d.sign, d.world(qb));
          sum += g[j] + (gb - g[j]) / theta;
          ++count;
        }
        if (count > 0) {
          g[i] = sum / count;
          part.defined[i] = 1;
        }
      }
  });
}


// Trilinear interpolation of a box field at local coordinates q over the cells where `defined` holds
// (all cells when it is null), with the weights renormalized over those cells; NaN when none is defined.
template <typename T>
double trilinear(const DenseDomain& d, const std::vector<T>& field, const std::vector<unsigned char>* defined,
                 const Vec3& q) {
  const auto& dims = d.dims();
  const int x0 = int(std::floor(q.x())), y0 = int(std::floor(q.y())), z0 = int(std::floor(q.z()));
  const double fx = q.x() - x0, fy = q.y() - y0, fz = q.z() - z0;
  double sum = 0.0, weight = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int x = x0 + (c & 1), y = y0 + ((c >> 1) & 1), z = z0 + ((c >> 2) & 1);
    if (x < 0 || y < 0 || z < 0 || x >= dims[0] || y >= dims[1] || z >= dims[2]) continue;
    const std::size_t i = d.problem.cell(x, y, z);
    if (defined && !(*defined)[i]) continue;
    const double w = ((c & 1) ? fx : 1 - fx) * (((c >> 1) & 1) ? fy : 1 - fy) * (((c >> 2) & 1) ? fz : 1 - fz);
    sum += w * double(field[i]);
    weight += w;
  }
  return weight > 1e-9 ? sum / weight : std::nan("");
}

// The normal speed u_n = -dPhi/dn at an interface point p (paper Eq. 8; method notes section 2) from
// Phi = Q (G + g): the singular part analytically, u_n = -Q (grad G . n + dg/dn), and dg/dn by the one-sided
// second-order difference along the inward normal through the Dirichlet value g(p) = -G(p):
// dg/dn = (3 g(p) - 4 g(p - s n) + g(p - 2 s n)) / (2 s). Differencing Phi itself instead would put the
// large curvature of G into the truncation error (-1.9 % on a sphere of 23 voxels with s = 2).
// s is two voxels so every trilinear corner of the nearer sample lies inside a flat interface; with one
// voxel some corners fall outside the one-cell ghost layer of g.
class InterfaceSpeed {
 public:
  static constexpr double kStep = 2.0;

  InterfaceSpeed(const DenseDomain& d, const HarmonicPart& g, double q) : d_(&d), g_(&g), q_(q) {}

  /// `p` in VDB index coordinates.
  double operator()(const Vec3& p) const {
    const Vec3 q(p.x() - d_->origin.x(), p.y() - d_->origin.y(), p.z() - d_->origin.z());
    Vec3 n;
    for (int k = 0; k < 3; ++k) {
      Vec3 e = Vec3::Zero();
      e[k] = 0.5;
      n[k] = trilinear(*d_, d_->phi, nullptr, q + e) - trilinear(*d_, d_->phi, nullptr, q - e);
    }
    const double len = n.norm();
    if (!(len > 1e-12)) return 0.0;
    return along(p, n / len);
  }

  /// The same with the unit normal `n` given (index coordinates).
  double along(const Vec3& p, const Vec3& n) const {
    const Vec3 q(p.x() - d_->origin.x(), p.y() - d_->origin.y(), p.z() - d_->origin.z());
    const Vec3 x = d_->world(q);
    const double g1 = trilinear(*d_, g_->g, &g_->defined, q - kStep * n);
    const double g2 = trilinear(*d_, g_->g, &g_->defined, q - 2.0 * kStep * n);
    if (!std::isfinite(g1) || !std::isfinite(g2)) return 0.0;
    if (d_->sign < 0) {
      // Original coordinates (method notes, section 8): Phi = -(Q / 4 pi)(1 - u) is the Kelvin transform
      // of the inverted potential, and the leaf moves inward at |x|^5 |grad Phi| (|x|^2 for velocities,
      // |x|^3 for the gradient); n points into the leaf, where u = 1. Differencing |x| u (4 pi g at the
      // image point) instead doubled the sphere-law error on a sphere of 20 voxels (1.2 % against 0.5 %).
      // Outside a convex leaf u falls off like R / r, for which the three-point difference underestimates the
      // slope by 2 (s h / R)^2 (2 % on a part 20 voxels across, the run's growth deficit per step on
      // hand.off); with a third sample the error is 6 (s h / R)^3.
      const double g3 = trilinear(*d_, g_->g, &g_->defined, q - 3.0 * kStep * n);
      const double du_dn = std::isfinite(g3) ? (11.0 - 18.0 * g1 + 9.0 * g2 - 2.0 * g3) / (6.0 * kStep * d_->h)
                                             : (3.0 - 4.0 * g1 + g2) / (2.0 * kStep * d_->h);
      return -q_ / (4.0 * M_PI) * std::pow(x.squaredNorm(), 2.5) * du_dn;
    }
    const double g0 = detail::unit_boundary_value(x);
    const double dg_dn = (3.0 * g0 - 4.0 * g1 + g2) / (2.0 * kStep * d_->h);
    const double dG_dn = x.dot(n) / (4.0 * M_PI * std::pow(x.norm(), 3));
    return -q_ * (dG_dn + dg_dn);
  }

 private:
  const DenseDomain* d_;
  const HarmonicPart* g_;
  double q_;
};

// Calls f(i, cell, q, theta) for every unknown cell i (box coordinates `cell`) and each of its neighbours on
// the leaf's side of the interface (phi >= 0; the Robin faces of the box's outer layer are not crossings):
// q is the interface point at fraction theta of the way, in box coordinates. The _in_plane form visits one
// interior plane z: planes are independent, so scans that only read can run them in parallel.
template <typename F>
void for_each_crossing_in_plane(const DenseDomain& d, double theta_min, int z, F&& f) {
  const auto& dims = d.dims();
  const std::size_t stride[3] = {1, std::size_t(dims[0]), std::size_t(dims[0]) * dims[1]};
  for (int y = 1; y < dims[1] - 1; ++y)
    for (int x = 1; x < dims[0] - 1; ++x) {
      const std::size_t i = d.problem.cell(x, y, z);
      if (!(d.problem.diagonal[i] > 0)) continue;
      for (int k = 0; k < 6; ++k) {
        const std::size_t j = (k & 1) ? i + stride[k / 2] : i - stride[k / 2];
        if (d.phi[j] < 0.f) continue;
        const double theta = detail::interface_fraction(d.phi[i], d.phi[j], theta_min);
        const int* o = detail::kAxisOffsets[k];
        f(i, Vec3(x, y, z), Vec3(x + theta * o[0], y + theta * o[1], z + theta * o[2]), theta);
      }
    }
}

template <typename F>
void for_each_crossing(const DenseDomain& d, double theta_min, F&& f) {
  for (int z = 1; z < d.dims()[2] - 1; ++z) for_each_crossing_in_plane(d, theta_min, z, f);
}

// The far field of the original-coordinates potential (method notes, section 8). Outside the leaf u is the
// single-layer potential of the charge sigma = -du/dn on it, h (1 - u_i) / theta per interface crossing
// of the Dirichlet stencil, so the box faces take du/dn + kappa u = f with f that operator applied to the
// charges' potential. kappa = x.n / |x|^2 makes the condition exact for a charge at the source, so f
// carries only the charges' offset from it, and f from the previous solve (lagged) contracts the error by
// at most l / (2 l + 1) per solve for the degree-l part (at most 0.2 for l = 1 with the leaf at 0.8 of the
// box). Charges are summed per block of kClusterCells^3 cells at their centroid and f is evaluated every
// kFaceStride cells of each face and interpolated bilinearly: both are smooth at the box's margin.
struct Charge {
  Vec3 y;
  double q = 0.0;
};
constexpr int kClusterCells = 4;
constexpr int kFaceStride = 8;
// Cells between the leaf's band and the Robin faces. 12 instead of 4 changed hand.off's step-1 front by 0.0013
// of its inverted volume's growth of 2.03 (0.06 %) for 1.6 times the unknowns (aed30b5).
constexpr int kFarFieldMargin = 4;

std::vector<Charge> leaf_charges(const DenseDomain& d, const std::vector<double>& u, double theta_min) {
  std::unordered_map<Coord, Charge> blocks;
  for_each_crossing(d, theta_min, [&](std::size_t i, const Vec3& cell, const Vec3& q, double theta) {
    const double charge = d.h * (1.0 - u[i]) / theta;
    Charge& c = blocks[Coord(int(cell.x()) / kClusterCells, int(cell.y()) / kClusterCells, int(cell.z()) / kClusterCells)];
    c.y += charge * d.world(q);
    c.q += charge;
  });
  std::vector<Charge> out;
  out.reserve(blocks.size());
  for (auto& [key, c] : blocks)
    if (c.q != 0.0) out.push_back({c.y / c.q, c.q});
  return out;
}

// f = (d/dn + kappa) of sum q / (4 pi |x - y|) at the box face point x with outward normal n.
double far_field_data(const std::vector<Charge>& charges, const Vec3& x, const Vec3& n) {
  const double kappa = x.dot(n) / x.squaredNorm();
  double f = 0.0;
  for (const Charge& c : charges) {
    const Vec3 r = x - c.y;
    const double inv = 1.0 / r.norm();
    f += c.q * inv * (kappa - r.dot(n) * inv * inv);
  }
  return f / (4.0 * M_PI);
}

// problem.rhs = base_rhs + f * weight on every Robin face.
void apply_far_field(DenseDomain& d, const std::vector<Charge>& charges) {
  d.problem.rhs = d.base_rhs;
  if (charges.empty()) return;
  const auto& dims = d.dims();
  for (int k = 0; k < 6; ++k) {
    const int a = k / 2, b = (a + 1) % 3, c = (a + 2) % 3;
    // The face's lattice: every kFaceStride cells over the unknowns' range [1, dims - 2], last one included.
    const auto lattice = [&](int axis) {
      std::vector<int> at;
      for (int v = 1; v < dims[axis] - 2; v += kFaceStride) at.push_back(v);
      at.push_back(dims[axis] - 2);
      return at;
    };
    const std::vector<int> lb = lattice(b), lc = lattice(c);
    const int plane = (k & 1) ? dims[a] - 2 : 1;
    Vec3 n = Vec3::Zero();
    n[a] = (k & 1) ? 1.0 : -1.0;
    std::vector<double> f(lb.size() * lc.size());
    tbb::parallel_for(std::size_t(0), f.size(), [&](std::size_t m) {
      Vec3 q;
      q[a] = plane + 0.5 * n[a];
      q[b] = lb[m % lb.size()];
      q[c] = lc[m / lb.size()];
      f[m] = far_field_data(charges, d.world(q), n);
    });
    const auto locate = [](const std::vector<int>& at, int v, double& t) {
      std::size_t m = std::min<std::size_t>((v - 1) / kFaceStride, at.size() - 2);
      t = double(v - at[m]) / double(at[m + 1] - at[m]);
      return m;
    };
    for (const detail::RobinFace& face : d.robin) {
      if (face.direction != k) continue;
      const std::size_t i = face.cell;
      const int idx[3] = {int(i % dims[0]), int(i / dims[0] % dims[1]), int(i / dims[0] / dims[1])};
      double tb = 0, tc = 0;
      const std::size_t mb = lb.size() > 1 ? locate(lb, idx[b], tb) : 0, mc = lc.size() > 1 ? locate(lc, idx[c], tc) : 0;
      const auto at = [&](std::size_t ib, std::size_t ic) {
        return f[std::min(ib, lb.size() - 1) + lb.size() * std::min(ic, lc.size() - 1)];
      };
      const double value = (1 - tb) * (1 - tc) * at(mb, mc) + tb * (1 - tc) * at(mb + 1, mc) +
                           (1 - tb) * tc * at(mb, mc + 1) + tb * tc * at(mb + 1, mc + 1);
      d.problem.rhs[i] += value * face.weight;
    }
  }
}

openvdb::math::BiasedGradientScheme spatial_scheme(AdvectionScheme s) {
  switch (s) {
    case AdvectionScheme::FirstOrder: return openvdb::math::FIRST_BIAS;
    case AdvectionScheme::Weno5: return openvdb::math::HJWENO5_BIAS;
  }
  throw UsageError("levelset: unknown advection scheme");
}

class LevelSetBackend final : public FlowBackend {
 public:
  explicit LevelSetBackend(const LevelSetOptions& options) : options_(options) {}

  std::string name() const override { return "levelset"; }

  void initialize(const SurfaceMesh& boundary, Interrupter& interrupter) override {
    stats_ = Stats{};
    step_ = 0;
    previous_ = Previous{};
    charges_.clear();
    contain_previous_ = false;
    if (boundary.empty()) throw InvalidInput("levelset: the inverted boundary is empty");
    const BoundingBox box = bounding_box(boundary);
    const double extent = (box.max - box.min).maxCoeff();
    if (!(extent > 0) || !std::isfinite(extent)) throw InvalidInput("levelset: the inverted boundary is degenerate");
    stats_.counts["switch_step"] = 0;
    if (options_.original_resolution > 0) {
      // The flow starts in original coordinates (method notes, section 8): the input's vertices are the
      // inverted boundary's, inverted back, and its flat triangles are exact there.
      ScopedTimer timer(stats_, "grid_build");
      VdbInterrupter vdb(interrupter);
      input_ = invert_mesh(boundary);
      const BoundingBox ob = bounding_box(input_);
      const double h = (ob.max - ob.min).maxCoeff() / options_.original_resolution;
      sign_ = -1;
      original_h_ = h;
      stats_.counts["original_voxel_size"] = h;
      stats_.counts["boundary_faces"] = double(input_.faces.size());
      phi_ = detail::mesh_to_sdf(input_, h, options_.band_half_width, options_.band_half_width, vdb);
      check_interrupt(interrupter, "levelset grid build");
      if (!(phi_->getConstAccessor().getValue(Coord(0)) < 0.f)) {
        throw SolverError("levelset: the source (origin) is not inside the level set of the input");
      }
      extract();
      return;
    }
    sign_ = 1;
    {
      ScopedTimer timer(stats_, "grid_build");
      VdbInterrupter vdb(interrupter);
      // The inverted boundary's flat triangles depart from the exact image of the input by up to two
      // voxels near the source (knot1.off: there leaf 1 lay outside the input over most of its area),
      // so the grid is built from it refined to a tenth of a voxel.
      const double h = extent / options_.resolution;
      input_ = refine_inverted(boundary, 0.1 * h);
      stats_.counts["boundary_faces"] = double(input_.faces.size());
      phi_ = detail::mesh_to_sdf(input_, h, options_.band_half_width, options_.band_half_width, vdb);
      check_interrupt(interrupter, "levelset grid build");
      if (!(phi_->getConstAccessor().getValue(Coord(0)) < 0.f)) {
        throw SolverError("levelset: the source (origin) is not inside the level set of the inverted boundary");
      }
    }
    extract();
  }

  void advance(double q, double dtau, Interrupter& interrupter) override {
    if (!phi_) throw UsageError("levelset: advance() before initialize()");
    if (!(q < 0) || !std::isfinite(q) || !(dtau > 0) || !std::isfinite(dtau)) {
      throw UsageError("levelset: the injection rate must be negative and dtau positive");
    }
    ++step_;
    held_ = 0;
    // The step is split into sub-steps that move the front by at most max_front_move voxels each: the
    // explicit update of a front whose speed comes from a Dirichlet problem is stiff. A bump of angular
    // degree l on a sphere of radius R decays like R^-(l+1); one frozen-velocity update that moves the front
    // by dR scales it by about 1 - (l+1) dR / R, and the grid carries l up to about pi R / h, so the update
    // amplifies the finest bumps unless dR < 2 h / pi (Heun: about the same); the advection's dissipation
    // damps those, and 1 voxel measured as good as 0.5. Measured on hand.off: with the whole driver step
    // (4 voxels late in the run) in one update, a dent of 0.6 voxels kept the sphericity at 1.4 to 2.3 %.
    const FloatGrid::Ptr step_start = phi_;
    double left = dtau;
    int substeps = 0;
    while (left > 0) {
      if (++substeps > kMaxSubsteps) {
        throw SolverError("levelset: more than " + std::to_string(kMaxSubsteps) + " sub-steps at step " +
                          std::to_string(step_));
      }
      const FloatGrid::Ptr start = phi_;
      const Velocity v0 = velocity(*phi_, q, left, true, interrupter);
      const double dt = v0.dt;
      FloatGrid::Ptr phi1 = phi_->deepCopy();
      advect(*phi1, *v0.field, dt, interrupter);
      FloatGrid::Ptr next = phi1;
      if (options_.time_order == 2) {
        // Heun: phi_new = (phi_0 + E(E(phi_0))) / 2, E one Euler step with the velocity of its own start.
        const Velocity v1 = velocity(*phi1, q, dt, false, interrupter);
        FloatGrid::Ptr phi2 = phi1->deepCopy();
        advect(*phi2, *v1.field, dt, interrupter);
        ScopedTimer timer(stats_, "renormalization");
        // The fronts of phi_0 and phi_2 are up to two shifts apart: both must be distances across that gap.
        const int widen = int(std::ceil(std::max(v0.shift_voxels, v1.shift_voxels))) + 2;
        FloatGrid::Ptr wide2 = openvdb::tools::dilateSdf(*phi2, widen);
        const FloatGrid::ConstAccessor acc0 = v0.wide->getConstAccessor();
        for (auto it = wide2->tree().beginValueOn(); it; ++it) it.setValue(0.5f * (*it + acc0.getValue(it.getCoord())));
        next = wide2;
      }
      {
        ScopedTimer timer(stats_, "renormalization");
        // Euler sub-steps keep the advection's own renormalization and are rebuilt once per driver step
        // (below): each rebuild through a mesh loses volume where the front is convex (the chord error),
        // and per sub-step that loss reached 5 % of a step's growth early on the default shape, against
        // -1 % to +1.6 % per step rebuilt once (measured, docs/levelset.md).
        phi_ = options_.time_order == 2 ? rebuild(*next, interrupter) : next;
        keep_outward(*phi_, *start, v0, dt);
      }
      hold_genus(*phi_, *start, true);
      left = dt < left ? left - dt : 0.0;
    }
    stats_.add_count("front_substeps", substeps);
    if (options_.time_order == 1) {
      ScopedTimer timer(stats_, "renormalization");
      FloatGrid::Ptr rebuilt = rebuild(*phi_, interrupter);
      // The rebuild may move the front inwards where it is convex (the chord error of its mesh), which
      // undoes the outward clamp of the sub-steps: keep phi at or below the grid it was rebuilt from.
      // On knot1.off this removed every leaf vertex found outside its predecessor after leaf 1.
      const FloatGrid::ConstAccessor before = phi_->getConstAccessor();
      if (sign_ > 0) {
        for (auto it = rebuilt->tree().beginValueOn(); it; ++it) {
          const float bound = before.getValue(it.getCoord());
          if (*it > bound) it.setValue(bound);
        }
      } else {
        // In original coordinates the chord error shrinks the leaf where it is convex, which near the source
        // is a large move in the inverted domain (lengths scale by 1 / |x|^2): the rebuild may neither shrink
        // the leaf nor let it reach the step's starting front.
        const FloatGrid::ConstAccessor start = step_start->getConstAccessor();
        const openvdb::math::Transform& xf = rebuilt->transform();
        for (auto it = rebuilt->tree().beginValueOn(); it; ++it) {
          const Coord c = it.getCoord();
          const float hi = before.getValue(c);
          const float lo = std::min(hi, start.getValue(c) + float(front_floor(xf.indexToWorld(c), xf.voxelSize()[0])));
          it.setValue(std::clamp(*it, lo, hi));
        }
      }
      phi_ = rebuilt;
    }
    // The rebuild may put back voxels the sub-steps held, or take others: the step's flips are checked anew.
    hold_genus(*phi_, *step_start, true);
    // A point the genus test holds is a sheet thinner than a voxel, which a new lattice would lose in
    // places and so open (the thin fin of tests/levelset: genus 0 to 2 at the switch): new grids wait until
    // no point needed holding in the step.
    if (sign_ > 0) {
      if (held_ == 0) resample(interrupter);
      keeping_topology([&] {
        keep_separated(*phi_, *step_start, surface_);
        if (contain_previous_) {
          // The first front after the switch must enclose the last one of the original grid, whose flat
          // triangles are exact in original coordinates: their exact images are sampled.
          ScopedTimer timer(stats_, "renormalization");
          contain(*phi_, surface_, 0.5, true);
          contain_previous_ = false;
        }
      });
    }
    if (step_ == 1 && options_.input_containment > 0) {
      // A voxel the genus test holds in the leaf leaves the input's pieces next to it outside the front; the
      // next pass asks them of the other corners of their tetrahedra.
      for (int pass = 0; pass < 4; ++pass)
        if (keeping_topology([&] { contain_input(*phi_, pass == 0); }) == 0) break;
      // What is still outside the front, past input_containment or where the genus test held a corner, is
      // where leaf 1 crosses the input.
      ScopedTimer timer(stats_, "renormalization");
      const ContainmentStats left = sign_ > 0 ? contain(*phi_, input_, 0.125, true, 0.0, false)
                                              : contain_flat(*phi_, input_, 0.0, false);
      stats_.counts["input_samples_lost"] = double(left.outside);
    }
    extract();
    if (sign_ < 0 && held_ == 0) switch_when_resolved(interrupter);
  }

  void save() override {
    saved_ = Saved{sign_, original_h_, charges_, contain_previous_, phi_, input_, surface_, step_,
                   stats_.counts["switch_step"]};
  }

  void restore() override {
    // The warm start is the taken-back try's last solution, a fair guess still, unless that try moved the flow
    // to the other grid, whose world coordinates are the other space's.
    if (sign_ != saved_.sign) previous_ = Previous{};
    sign_ = saved_.sign;
    original_h_ = saved_.original_h;
    charges_ = saved_.charges;
    contain_previous_ = saved_.contain_previous;
    phi_ = saved_.phi->deepCopy();
    input_ = saved_.input;
    surface_ = saved_.surface;
    step_ = saved_.step;
    stats_.counts["switch_step"] = saved_.switch_step;
  }

  // The grid bit for bit (OpenVDB's own stream format, lossless), the warm start and the far-field charges, so
  // that a resumed flow takes the same solves and so the same steps.
  void write_state(StateWriter& w) const override {
    std::ostringstream grid;
    openvdb::io::Stream(grid).write(openvdb::GridCPtrVec{phi_});
    w.put_all(grid.str(), sign_, original_h_, std::uint64_t(charges_.size()));
    for (const Charge& c : charges_) w.put_all(c.y, c.q);
    w.put_all(contain_previous_, input_, surface_, stats_, step_,
              std::array<int, 3>{previous_.origin.x(), previous_.origin.y(), previous_.origin.z()}, previous_.dims,
              previous_.h, previous_.g, previous_.unknown);
  }

  void read_state(StateReader& r, Interrupter&) override {
    std::istringstream grid(r.get<std::string>());
    openvdb::GridPtrVecPtr grids;
    try {
      grids = openvdb::io::Stream(grid).getGrids();
    } catch (const openvdb::Exception& e) {
      r.fail(std::string("its grid cannot be read: ") + e.what());
    }
    if (!grids || grids->size() != 1 || !openvdb::gridPtrCast<FloatGrid>(grids->front())) r.fail("it holds no float grid");
    phi_ = openvdb::gridPtrCast<FloatGrid>(grids->front());
    r.get_all(sign_, original_h_);
    charges_.clear();
    for (auto n = r.get<std::uint64_t>(); n > 0; --n) {
      Charge c;
      r.get_all(c.y, c.q);
      charges_.push_back(c);
    }
    std::array<int, 3> origin{};
    previous_ = Previous{};
    r.get_all(contain_previous_, input_, surface_, stats_, step_, origin, previous_.dims, previous_.h, previous_.g,
              previous_.unknown);
    previous_.origin = Coord(origin[0], origin[1], origin[2]);
    const std::size_t cells = std::size_t(previous_.dims[0]) * previous_.dims[1] * previous_.dims[2];
    if (previous_.g.size() != previous_.unknown.size() || (previous_.h > 0 && previous_.g.size() != cells)) {
      r.fail("its warm start does not fit its box");
    }
  }

  SurfaceMesh free_surface() const override { return surface_; }
  const Stats& stats() const override { return stats_; }

  std::map<std::string, double> option_values() const override { return option_table_values(options_); }

 private:
  struct Velocity {
    Vec3SGrid::Ptr field;   ///< u_n n over a band that covers the front's sweep during dt
    FloatGrid::Ptr wide;    ///< the level set widened to that band
    double dt = 0.0;            ///< the time this velocity is used for
    double shift_voxels = 0.0;  ///< max u_n * dt / h
  };

  static constexpr int kMaxSubsteps = 1000;
  // The 14 Kuhn neighbours of a lattice point (kuhn_neighbour), as offsets.
  inline static const std::array<Coord, 14> kAround = [] {
    std::array<Coord, 14> a;
    for (int k = 0; k < 14; ++k) {
      const auto n = kuhn_neighbour(k);
      a[k] = Coord(n[0], n[1], n[2]);
    }
    return a;
  }();

  // The previous solution, for the warm start (mapped by world position, so it survives coarsening).
  struct Previous {
    Coord origin;
    std::array<int, 3> dims{0, 0, 0};
    double h = 0.0;
    std::vector<double> g;
    std::vector<unsigned char> unknown;
  };

  void initial_guess(const DenseDomain& d, std::vector<double>& x) const {
    x.assign(d.problem.size(), 0.0);
    const auto& dims = d.dims();
    for (int z = 1; z < dims[2] - 1; ++z)
      for (int y = 1; y < dims[1] - 1; ++y)
        for (int xx = 1; xx < dims[0] - 1; ++xx) {
          const std::size_t i = d.problem.cell(xx, y, z);
          if (!(d.problem.diagonal[i] > 0)) continue;
          const Vec3 w = d.world(Vec3(xx, y, z));
          if (previous_.h > 0) {
            const Vec3 o = w / previous_.h;
            const int px = int(std::lround(o.x())) - previous_.origin.x();
            const int py = int(std::lround(o.y())) - previous_.origin.y();
            const int pz = int(std::lround(o.z())) - previous_.origin.z();
            const auto& pd = previous_.dims;
            if (px >= 0 && py >= 0 && pz >= 0 && px < pd[0] && py < pd[1] && pz < pd[2]) {
              const std::size_t j = px + std::size_t(pd[0]) * (py + std::size_t(pd[1]) * pz);
              if (previous_.unknown[j]) {
                x[i] = previous_.g[j];
                continue;
              }
            }
          }
          // g equals -G at the interface and is smooth: the boundary data itself is a fair first guess
          // (for u too: cells new to the domain are the ones the front has just left, where u is near 1).
          x[i] = d.sign > 0 ? detail::unit_boundary_value(w.norm() > d.h ? w : Vec3(d.h, 0, 0)) : 1.0;
        }
  }

  // The velocity of the front of `phi` for injection rate q, over a band wide enough for the time it is used:
  // `time` itself, or (split) the largest time time / n, n integer, over which the front moves at most
  // max_front_move voxels.
  Velocity velocity(const FloatGrid& phi, double q, double time, bool split, Interrupter& interrupter) {
    // The box and the solution live in members, so their memory is reused from solve to solve.
    DenseDomain& d = domain_;
    std::vector<double>& g = solution_.g;
    // The potential's lattice, in the front's voxels (potential_coarsening on the original grid).
    const int lattice = sign_ > 0 ? 1 : options_.potential_coarsening;
    {
      ScopedTimer timer(stats_, "potential_solve");
      detail::make_dense_domain(phi, options_.theta_min, sign_,
                                sign_ > 0 ? 2 : kFarFieldMargin + int(std::ceil(options_.band_half_width)), d,
                                lattice);
      initial_guess(d, g);
      PotentialSolverOptions so;
      so.relative_tolerance = options_.solver_tolerance;
      so.max_iterations = options_.solver_max_iterations;
      so.interrupted = [&] { return interrupter.wasInterrupted(); };
      // Original coordinates: the far-field data come from the charges of the previous solve; the first
      // solve on a grid repeats until they have settled (three passes: the lag contracts by 0.2 or less).
      const int passes = sign_ > 0 ? 1 : (charges_.empty() ? 3 : 1);
      PotentialSolveResult r;
      for (int pass = 0; pass < passes; ++pass) {
        if (sign_ < 0) apply_far_field(d, charges_);
        r = solve_dirichlet(d.problem, g, so, &workspace_);
        stats_.add_count("solver_iterations", r.iterations);
        stats_.add_count("potential_solves", 1);
        if (r.interrupted) throw Interrupted("interrupted during levelset potential solve");
        if (!r.converged) break;
        if (sign_ < 0) charges_ = leaf_charges(d, g, options_.theta_min);
      }
      double unknowns = 0;
      for (float v : d.problem.diagonal) unknowns += v > 0;
      stats_.counts["interior_voxels"] = unknowns;
      if (!r.converged) {
        throw SolverError("levelset: the potential solve did not converge at step " + std::to_string(step_) +
                          " (relative residual " + std::to_string(r.relative_residual) + " after " +
                          std::to_string(r.iterations) + " iterations)");
      }
    }
    check_interrupt(interrupter, "levelset potential solve");

    ScopedTimer timer(stats_, "speed_extension");
    extend_across_interface(d, options_.theta_min, solution_);
    const InterfaceSpeed speed(d, solution_, q);
    // The largest interface speed sets how far the front moves, so how wide the velocity band must be.
    const Vec3 origin(d.origin.x(), d.origin.y(), d.origin.z());
    const double max_speed = tbb::parallel_reduce(
        tbb::blocked_range<int>(1, d.dims()[2] - 1), 0.0,
        [&](const tbb::blocked_range<int>& r, double m) {
          for (int z = r.begin(); z != r.end(); ++z) {
            for_each_crossing_in_plane(d, options_.theta_min, z, [&](std::size_t, const Vec3&, const Vec3& q, double) {
              m = std::max(m, speed(q + origin));
            });
          }
          return m;
        },
        [](double a, double b) { return std::max(a, b); });
    if (!std::isfinite(max_speed) || !(max_speed > 0)) {
      throw SolverError("levelset: no positive finite interface speed at step " + std::to_string(step_));
    }
    Velocity v;
    v.dt = time;
    // Sub-steps are counted in the potential's voxels, the scale of the stiffness bound (front features
    // finer than that do not feed back into the potential); the band widening in the front's.
    if (split) {
      const double move = max_speed * time / d.h;
      v.dt = time / std::max(1.0, std::ceil(move / options_.max_front_move - 1e-9));
    }
    const double h = phi.voxelSize()[0];
    v.shift_voxels = max_speed * v.dt / h;
    // The front moves outward by up to shift_voxels, and the advection and the outward clamp read the velocity
    // on the moved front's band: band_half_width voxels beyond it.
    const int dilation = int(std::ceil(v.shift_voxels));
    v.wide = openvdb::tools::dilateSdf(phi, dilation);
    check_interrupt(interrupter, "levelset speed extension");
    // Closest-point extension: every band voxel x takes the speed of its nearest interface point
    // x - phi(x) n(x), n = grad phi / |grad phi| (phi is a signed distance), i.e. the speed is constant
    // along the normals, which is what the fast-sweeping tools::sdfToExt computes by sweeping; evaluated
    // directly per voxel it needs no sweeps and runs in parallel over the leaf nodes.
    v.field = Vec3SGrid::create(
        std::make_shared<openvdb::Vec3STree>(v.wide->tree(), openvdb::Vec3s(0.f), openvdb::TopologyCopy()));
    v.field->setTransform(phi.transform().copy());
    const float inv_h = float(1.0 / h);
    openvdb::tree::LeafManager<openvdb::Vec3STree> leaves(v.field->tree());
    leaves.foreach([&](openvdb::Vec3STree::LeafNodeType& leaf, std::size_t) {
      const FloatGrid::ConstAccessor pa = v.wide->getConstAccessor();
      for (auto it = leaf.beginValueOn(); it; ++it) {
        const Coord c = it.getCoord();
        const openvdb::Vec3s grad(pa.getValue(c.offsetBy(1, 0, 0)) - pa.getValue(c.offsetBy(-1, 0, 0)),
                                  pa.getValue(c.offsetBy(0, 1, 0)) - pa.getValue(c.offsetBy(0, -1, 0)),
                                  pa.getValue(c.offsetBy(0, 0, 1)) - pa.getValue(c.offsetBy(0, 0, -1)));
        const float len = grad.length();
        if (!(len > 1e-12f)) {
          it.setValue(openvdb::Vec3s(0.f));
          continue;
        }
        // The normal out of the solve's domain (the leaf's inward normal in original coordinates).
        const openvdb::Vec3s n = grad * (float(sign_) / len);
        const openvdb::Vec3s p = c.asVec3s() - (pa.getValue(c) * inv_h * float(sign_)) * n;
        // A signed distance has the same gradient all along a normal line, so the voxel's own normal is
        // the interface normal at its closest point: reusing it saves the six interpolations of phi that
        // operator() spends on the normal, most of the extension's work.
        double un = speed.along(Vec3(p[0], p[1], p[2]) / lattice, Vec3(n[0], n[1], n[2]));
        if (sign_ < 0 && un > 0) {
          // In original coordinates the speed grows like |x|^4 as the front closes in on the source (the
          // sphere law, dr/dt = -k r^4), so the speed frozen at the sub-step's start overshoots: on a sphere
          // of 20 voxels at half a voxel per sub-step the inverted volume gained 1.45 % too much per step
          // (0.44 % with this). The front moves by the exact sphere-law distance instead, for the radial
          // part of its motion.
          const Vec3 x = h * Vec3(p[0], p[1], p[2]);
          const double eps = -x.dot(Vec3(n[0], n[1], n[2])) / x.squaredNorm() * un * v.dt;
          if (eps > 1e-9) un *= (1.0 - std::pow(1.0 + 3.0 * eps, -1.0 / 3.0)) / eps;
        } else if (sign_ > 0 && un > 0) {
          // In the inverted domain the front slows as it grows (dR/dt = |Q| / (4 pi R^2), R^3 linear in t), so
          // the frozen speed overshoots there: hand.off's inverted-grid steps gained 0.5 to 0.9 % more than
          // they injected. The same exact sphere-law distance for the radial part.
          const Vec3 x = h * Vec3(p[0], p[1], p[2]);
          const double eps = x.dot(Vec3(n[0], n[1], n[2])) / x.squaredNorm() * un * v.dt;
          if (eps > 1e-9) un *= (std::cbrt(1.0 + 3.0 * eps) - 1.0) / eps;
        }
        it.setValue(n * float(std::max(0.0, un)));
      }
    });
    // The solution is the next solve's warm start, taken over rather than copied (initial_guess reads only
    // the unknowns, not the ghost values of the extension).
    previous_.origin = d.origin;
    previous_.dims = d.dims();
    previous_.h = d.h;
    previous_.g.swap(g);
    previous_.unknown.resize(previous_.g.size());
    for (std::size_t i = 0; i < previous_.g.size(); ++i) previous_.unknown[i] = d.problem.diagonal[i] > 0;
    return v;
  }

  FloatGrid::Ptr rebuild(const FloatGrid& phi, Interrupter& interrupter) {
    VdbInterrupter vdb(interrupter);
    const float hw = float(options_.band_half_width);
    FloatGrid::Ptr out = openvdb::tools::levelSetRebuild(phi, 0.f, hw, hw, nullptr, &vdb);
    check_interrupt(interrupter, "levelset renormalization");
    return out;
  }

  // The exact front only moves outward (u_n > 0), by about u_n dt over the sub-step; advection,
  // averaging and rebuilding each move it by a small fraction of a voxel either way. Where the front is
  // slow (the far side of a handle, pockets, late leaves around a region the front has passed) that
  // noise exceeds the true move and consecutive fronts cross, so the leaves are not nested. Clamping
  // phi <= phi_start - max(u_n dt / 2, min_front_move h) (both distances on the same grid) makes every
  // point of the new front lie at least half its own predicted move outside the old one, and changes
  // nothing where the scheme already moved it that far. The floor makes the order strict at every voxel
  // even where u_n dt rounds to nothing, so the marching-tetrahedra fronts of one grid cannot meet
  // (extract()); at 1e-3 voxels per sub-step it adds far less than the volume law's own error.
  // `start` is the grid the previous front was extracted from (not its dilated copy, whose fast sweeping
  // moves the zero crossing slightly). The clamp alone keeps the outward half of that drift, so near the old
  // front the move is also capped at 1.5 u_n dt plus one floor: on the original grid the kept drift near the
  // source was most of knot1.off's step-1 inverted growth (7.6 for 1.6 injected; 3.0 capped). With ten floors
  // its steps 2 to 4 still grew the inverted volume by 0.16 more than they injected (0.10 to 0.13), 0.025
  // with one, where near the source the true move per sub-step is a few floors.
  void keep_outward(FloatGrid& phi, const FloatGrid& start, const Velocity& v, double dt) {
    const FloatGrid::ConstAccessor old = start.getConstAccessor();
    const Vec3SGrid::ConstAccessor vel = v.field->getConstAccessor();
    const float fdt = float(dt);
    const float s = float(sign_);  // original coordinates: the leaf only shrinks, phi only grows
    const openvdb::math::Transform& xf = start.transform();
    const double h = start.voxelSize()[0];
    double clamped = 0, capped = 0;
    for (auto it = phi.tree().beginValueOn(); it; ++it) {
      const Coord c = it.getCoord();
      const float floor = float(front_floor(xf.indexToWorld(c), h));
      const float was = s * old.getValue(c), move = fdt * vel.getValue(c).length();
      const float bound = was - std::max(floor, 0.5f * move);
      if (s * *it > bound) {
        it.setValue(s * bound);
        ++clamped;
      } else if (std::abs(was) < 1.5 * h && s * *it < was - 1.5f * move - floor) {
        it.setValue(s * (was - 1.5f * move - floor));
        ++capped;
      }
    }
    stats_.add_count("outward_clamped_voxels", clamped);
    stats_.add_count("move_capped_voxels", capped);
  }

  // Runs `correct` on phi_, then takes back, by the genus test without cuts, its flips that would change
  // the front's topology: a correction of the flow may not. Returns the number held.
  template <class Correction>
  std::size_t keeping_topology(Correction&& correct) {
    const FloatGrid::Ptr before = options_.keep_genus ? phi_->deepCopy() : nullptr;
    correct();
    return before ? hold_genus(*phi_, *before, false) : 0;
  }

  // Whether a value of the grid lies in the leaf (the dry side): phi < 0 on the original grid, phi >= 0 on
  // the inverted one (whose inside, phi < 0, is the fluid), as marching_tetrahedra() classifies it.
  bool dry(float phi) const { return sign_ < 0 ? phi < 0.f : !(phi < 0.f); }

  // keep_genus (docs/levelset.md, step 8): the voxels turned wet since `ref` (same lattice) go one at a time,
  // farthest-moved first, each only while its wet Kuhn neighbours form one piece: joining two would open a
  // hole through the leaf (elephant.off's ear opened in 13 at once). With `cuts` a flip may part its dry
  // neighbours (a neck pinched: a handle closes, or a part comes off); the corrections may not. A held voxel
  // stays dry at min(its value in ref, 1e-3 h): the fronts stay ordered, as its wet neighbours still move.
  // Returns the number held.
  std::size_t hold_genus(FloatGrid& phi, const FloatGrid& ref, bool cuts) {
    if (!options_.keep_genus) return 0;
    ScopedTimer timer(stats_, "renormalization");
    struct Flip {
      Coord c;
      float value, was;
    };
    std::vector<Flip> flips;
    const FloatGrid::ConstAccessor old = ref.getConstAccessor();
    for (auto it = phi.tree().cbeginValueOn(); it; ++it) {
      const float was = old.getValue(it.getCoord());
      if (!dry(*it) && dry(was)) flips.push_back({it.getCoord(), *it, was});
    }
    if (flips.empty()) return 0;
    const float s = float(sign_), cap = float(1e-3 * phi.voxelSize()[0]);
    std::sort(flips.begin(), flips.end(), [&](const Flip& a, const Flip& b) { return s * a.value < s * b.value; });
    FloatGrid::Accessor acc = phi.getAccessor();
    for (const Flip& f : flips) acc.setValue(f.c, s * std::min(s * f.was, cap));
    std::vector<char> done(flips.size(), 0);
    std::size_t held = flips.size();
    for (bool changed = true; changed;) {
      changed = false;
      for (std::size_t i = 0; i < flips.size(); ++i) {
        if (done[i]) continue;
        std::uint16_t wet = 0;
        for (int k = 0; k < 14; ++k)
          if (!dry(acc.getValue(flips[i].c + kAround[k]))) wet |= std::uint16_t(1u << k);
        if (kuhn_link_components(wet) != 1) continue;
        const std::uint16_t dry_mask = std::uint16_t(~wet & 0x3FFF);
        if (!cuts && kuhn_link_components(dry_mask) != 1) continue;
        acc.setValue(flips[i].c, flips[i].value);
        done[i] = 1;
        --held;
        changed = true;
      }
    }
    stats_.add_count("genus_held_voxels", double(held));
    held_ += held;
    return held;
  }

  // Leaves are inverted vertex by vertex (leaves/leaf.cpp), so each flat triangle of a front becomes a
  // flat triangle in original coordinates, while the exact image of the triangle is a patch of a sphere
  // through the source. For a triangle of longest edge e at distance R from the source (inverted
  // coordinates) the patch bows away from the flat triangle by at most about e^2 / (3 R^3) in original
  // coordinates, and a gap s between two fronts there becomes s / R^2. Two fronts that are disjoint in the
  // inverted domain can therefore cross as leaves where they are closer than e^2 / (3 R): on the slow far
  // side of the domain, and late around the region the front has passed, where the true move per step is
  // tiny (measured: 6 of 24 consecutive pairs on the solid torus). Marching-tetrahedra edges are at most
  // sqrt(3) h, so a gap of leaf_separation * h^2 / R with leaf_separation > 1 keeps the bow below the gap.
  // The clamp enforces it per driver step on the lattice of the new grid against the interpolant the
  // previous front was extracted from (kuhn_interpolate), where all eight corners of the old cube are in
  // its band (elsewhere the front moved much farther). On one grid that orders the two interpolants
  // everywhere. After a resample it does not: the coarse interpolant can bulge past a finer front between
  // its lattice points (eight.off: 7 vertices of the old front outside the new one by 0.07 voxels, at a
  // corner of the slow far side), so then every vertex and face centroid of the previous front `before`
  // is checked and the eight corners of its cube lowered until it lies the gap inside the new front.
  // The outward clamp's floor at `world`: min_front_move voxels, times |x|^2 in original coordinates, where a
  // move d there is d / |x|^2 in the inverted domain whose volume the driver checks (measured on a torus 0.08
  // from the source: a uniform floor added 190 to an inverted volume of 4843 in step 1, for 2 injected).
  double front_floor(const openvdb::Vec3d& world, double h) const {
    return options_.min_front_move * h * (sign_ > 0 ? 1.0 : std::min(1.0, world.lengthSqr()));
  }

  // The gap keep_separated() enforces at `world` on a grid of voxel size h: leaf_separation * h^2 / R.
  double separation_gap(const Vec3& world, double h) const {
    return options_.leaf_separation * h * h / std::max(world.norm(), h);
  }

  void keep_separated(FloatGrid& phi, const FloatGrid& start, const SurfaceMesh& before) {
    if (options_.leaf_separation <= 0) return;
    ScopedTimer timer(stats_, "renormalization");
    const openvdb::math::Transform& from = start.transform();
    const openvdb::math::Transform& to = phi.transform();
    const double h = phi.voxelSize()[0];
    double clamped = 0;
    {
      const FloatGrid::ConstAccessor old = start.getConstAccessor();
      for (auto it = phi.tree().beginValueOn(); it; ++it) {
        const openvdb::Vec3d world = to.indexToWorld(it.getCoord());
        const openvdb::Vec3d x = from.worldToIndex(world);
        bool banded = true;
        const auto sample = [&](int i, int j, int k) {
          float v = 0.f;
          banded = old.probeValue(Coord(i, j, k), v) && banded;
          return v;
        };
        const double was = kuhn_interpolate(sample, Vec3(x[0], x[1], x[2]));
        if (!banded) continue;
        const float bound = float(was - separation_gap(Vec3(world[0], world[1], world[2]), h));
        if (*it > bound) {
          it.setValue(bound);
          ++clamped;
        }
      }
    }
    if (to != from) contain(phi, before, 0.5, false);
    stats_.add_count("separation_clamped_voxels", clamped);
  }

  struct ContainmentStats {
    std::size_t outside = 0;      ///< samples outside the front or within the gap of it
    double largest_excess = 0.0;  ///< voxels
  };

  // One containment pass: the largest lowering each lattice point is asked for, and the counts.
  struct Demands {
    Demands(double voxel, double farthest) : h(voxel), max_excess(farthest) {}
    double h;           ///< voxel size
    double max_excess;  ///< voxels; points farther out are left
    ContainmentStats stats;
    std::unordered_map<Coord, double> lower;

    // Whether a point `excess` (length) lies outside the front, or within the gap of it (counted).
    bool outside(double excess) {
      if (excess <= 0) return false;
      ++stats.outside;
      stats.largest_excess = std::max(stats.largest_excess, excess / h);
      return true;
    }
    // Whether such a point is to be contained.
    bool wanted(double excess) { return outside(excess) && excess <= max_excess * h; }
    void ask(const Coord& c, double excess) {
      double& d = lower[c];
      d = std::max(d, excess);
    }
  };

  // On the inverted grid: lowers phi so that its interpolant (the front extract() returns) is at most
  // -separation_gap() at sample points of `surface`: the front then encloses the surface with that gap, to
  // within the sampling (whose error is second order in the spacing). Samples are `spacing` voxels apart on
  // the flat faces or, with `exact_images`, the exact images of affine points of the faces' preimages (the
  // faces are flat in the other space). Samples farther out than `max_excess` voxels are left (with 0 and
  // without `with_gap` the call only counts the samples outside the front). Lowering all
  // eight corners of a point's cube by d lowers the interpolant there by exactly d, so one pass with the
  // largest demand per corner suffices.
  ContainmentStats contain(FloatGrid& phi, const SurfaceMesh& surface, double spacing_voxels, bool exact_images,
                           double max_excess = std::numeric_limits<double>::infinity(), bool with_gap = true) {
    const openvdb::math::Transform& xf = phi.transform();
    const double h = phi.voxelSize()[0];
    Demands ds(h, max_excess);
    const FloatGrid::ConstAccessor acc = phi.getConstAccessor();
    const auto sample = [&](int i, int j, int k) { return acc.getValue(Coord(i, j, k)); };
    const auto demand = [&](const Vec3& p) {
      const openvdb::Vec3d x = xf.worldToIndex(openvdb::Vec3d(p.x(), p.y(), p.z()));
      const double excess =
          sign_ * kuhn_interpolate(sample, Vec3(x[0], x[1], x[2])) + (with_gap ? separation_gap(p, h) : 0.0);
      if (!ds.wanted(excess)) return;
      const Coord base = Coord::floor(x);
      for (int k = 0; k < 8; ++k) ds.ask(base.offsetBy(k & 1, (k >> 1) & 1, (k >> 2) & 1), excess);
    };
    for (const Face& f : surface.faces) {
      const Vec3 &a = surface.vertices[f[0]], &b = surface.vertices[f[1]], &e = surface.vertices[f[2]];
      const double longest = std::max({(b - a).norm(), (e - b).norm(), (a - e).norm()});
      const int n = std::max(1, int(std::ceil(longest / (spacing_voxels * h))));
      // Exact samples are affine points of the face's preimage, inverted back.
      const Vec3 A = exact_images ? invert(a) : a, B = exact_images ? invert(b) : b, E = exact_images ? invert(e) : e;
      for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j) {
          const Vec3 x = A + (double(i) / n) * (B - A) + (double(j) / n) * (E - A);
          demand(exact_images ? invert(x) : x);
        }
    }
    return lower_corners(phi, ds);
  }

  // Lowers sign * phi by the demands at each lattice point, activating the voxels of every cube around a
  // lowered one: extract() visits the cube of each active voxel (as its minimum corner).
  ContainmentStats lower_corners(FloatGrid& phi, const Demands& ds) {
    FloatGrid::Accessor out = phi.getAccessor();
    for (const auto& [ijk, d] : ds.lower) {
      out.setValueOn(ijk, out.getValue(ijk) - float(sign_) * float(d));
      for (int k = 1; k < 8; ++k) {
        const Coord n = ijk.offsetBy(-(k & 1), -((k >> 1) & 1), -((k >> 2) & 1));
        // getValue() returns a reference into the tree; for a voxel of a tile, setValueOn() replaces the
        // tile with a leaf and that reference with the child pointer, so the value must be copied first.
        // Passing the reference activated voxels with garbage (about -1e-33), which made the front a
        // speck far from the input or, in the next advection, NaN (knot1.off, 4 of 8 runs).
        const float value = out.getValue(n);
        if (!out.isValueOn(n)) out.setValueOn(n, value);
      }
    }
    stats_.add_count("contained_voxels", double(ds.lower.size()));
    return ds.stats;
  }

  // Every later front must enclose the input's image (the exact flow only moves outward), but the grid's
  // first front is the input only to within the grid's error: where the first step barely moves it (the
  // slow far side, and the source's side, where the speed falls like |x|^5), leaf 1 came out outside the
  // input (elephant.off, armadillo.off: up to 300 of 2000 sampled vertices, depth up to 7e-4 of the size).
  // So after the first step the front is made to lie inside the input, with a gap, by lowering phi.
  // What lies farther outside than input_containment voxels (on the original grid, a region with any part
  // that far out: contain_flat) is a feature the grid lost, parts it fused or a cavity behind a narrow
  // opening, which a correction of the first step does not carve back.
  void contain_input(FloatGrid& phi, bool report) {
    ScopedTimer timer(stats_, "renormalization");
    // On the inverted grid the input's faces are curved: samples h / 8 apart of their exact images (the
    // refined boundary's vertices are exact images, so an affine point of a refined face's preimage lies on
    // an input face), with the gap of keep_separated().
    const ContainmentStats c = sign_ > 0 ? contain(phi, input_, 0.125, true, options_.input_containment)
                                         : contain_flat(phi, input_, options_.input_containment);
    if (!report) return;
    stats_.counts["input_samples_outside"] = double(c.outside);
    stats_.counts["input_largest_excess"] = c.largest_excess;
  }

  // On the original grid the input's faces are flat and the front is the zero set of the Kuhn interpolant,
  // linear on each piece of a face within one tetrahedron (for_each_kuhn_piece), so the piece lies the gap
  // inside once its vertices do: no sampling error. The gap is the outward clamp's floor, which orders the
  // fronts strictly. Each vertex p short by e_p asks its tetrahedron's corners for the least lowering that
  // brings it in, e_p lambda_c / |lambda|^2 (lambda its barycentric coordinates), largest shortfalls first;
  // lowering only adds, so each demand met stays met. Lowering all four corners by the piece's largest
  // shortfall moved the front in about a voxel around every piece: knot1.off's step 1 grew the inverted volume
  // by 6.07 for 0.11 injected, 0.25 without any containment. `outside` counts the pieces.
  ContainmentStats contain_flat(FloatGrid& phi, const SurfaceMesh& surface, double max_excess, bool with_gap = true) {
    const openvdb::math::Transform& xf = phi.transform();
    const double h = phi.voxelSize()[0];
    Demands ds(h, max_excess);
    const FloatGrid::ConstAccessor acc = phi.getConstAccessor();
    const auto sample = [&](int i, int j, int k) { return acc.getValue(Coord(i, j, k)); };
    // Each vertex of a piece outside the front, with its piece's largest excess and its face.
    struct Outside {
      std::array<Coord, 4> corners;
      std::array<double, 4> lambda;
      double e, piece;
      std::size_t face;
    };
    std::vector<Outside> outside;
    std::vector<double> excess, face_excess(surface.faces.size(), 0.0);
    for (std::size_t fi = 0; fi < surface.faces.size(); ++fi) {
      const Face& f = surface.faces[fi];
      std::array<Vec3, 3> t;
      for (int m = 0; m < 3; ++m) {
        const Vec3& v = surface.vertices[f[m]];
        const openvdb::Vec3d x = xf.worldToIndex(openvdb::Vec3d(v.x(), v.y(), v.z()));
        t[m] = Vec3(x[0], x[1], x[2]);
      }
      for_each_kuhn_piece(t, [&](const std::array<std::array<int, 3>, 4>& corners, const std::vector<Vec3>& polygon) {
        excess.clear();
        for (const Vec3& x : polygon) {
          const openvdb::Vec3d w = xf.indexToWorld(openvdb::Vec3d(x.x(), x.y(), x.z()));
          excess.push_back(sign_ * kuhn_interpolate(sample, x) + (with_gap ? front_floor(w, h) : 0.0));
        }
        const double worst = *std::max_element(excess.begin(), excess.end());
        if (!ds.outside(worst)) return;
        face_excess[fi] = std::max(face_excess[fi], worst);
        std::array<Coord, 4> c;
        for (int m = 0; m < 4; ++m) c[m] = Coord(corners[m][0], corners[m][1], corners[m][2]);
        for (std::size_t v = 0; v < polygon.size(); ++v)
          if (excess[v] > 0) outside.push_back({c, kuhn_barycentric(corners, polygon[v]), excess[v], worst, fi});
      });
    }
    // A region of the input more than a voxel outside the front (faces sharing a vertex) is a gap the grid
    // filled. It is opened whole when all of it lies within max_excess voxels (hand.off's fingers, 1.44) and
    // left otherwise: carving only its rim left grooves that the flow pinched into loose parts (homer.off,
    // leaf 3 in 7 components). Within a voxel, the grid's own error, every piece is contained up to max_excess.
    std::vector<int> root(surface.vertices.size());
    for (std::size_t v = 0; v < root.size(); ++v) root[v] = int(v);
    const auto find = [&](int v) {
      while (root[v] != v) v = root[v] = root[root[v]];
      return v;
    };
    const auto deep = [&](std::size_t fi) { return face_excess[fi] > h; };
    for (std::size_t fi = 0; fi < surface.faces.size(); ++fi)
      if (deep(fi))
        for (int m = 1; m < 3; ++m) root[find(surface.faces[fi][m])] = find(surface.faces[fi][0]);
    std::vector<double> region(surface.vertices.size(), 0.0);
    for (std::size_t fi = 0; fi < surface.faces.size(); ++fi) {
      if (!deep(fi)) continue;
      double& r = region[find(surface.faces[fi][0])];
      r = std::max(r, face_excess[fi]);
    }
    struct Shortfall {
      std::array<double*, 4> corner;  // into ds.lower, whose entries stay where they are
      std::array<double, 4> lambda;
      double e;
    };
    std::vector<Shortfall> shortfalls;
    for (const Outside& o : outside) {
      const bool opened = deep(o.face) && region[find(surface.faces[o.face][0])] <= max_excess * h;
      if (!opened && o.piece > std::min(1.0, max_excess) * h) continue;
      std::array<double*, 4> at;
      for (int m = 0; m < 4; ++m) at[m] = &ds.lower[o.corners[m]];
      shortfalls.push_back({at, o.lambda, o.e});
    }
    std::sort(shortfalls.begin(), shortfalls.end(), [](const Shortfall& a, const Shortfall& b) { return a.e > b.e; });
    for (const Shortfall& d : shortfalls) {
      double met = 0.0, norm = 0.0;
      for (int m = 0; m < 4; ++m) {
        met += d.lambda[m] * *d.corner[m];
        norm += d.lambda[m] * d.lambda[m];
      }
      if (met >= d.e) continue;
      for (int m = 0; m < 4; ++m) *d.corner[m] += (d.e - met) * d.lambda[m] / norm;
    }
    // Corners no shortfall needed stay as they are (lower_corners would activate their cubes).
    for (auto it = ds.lower.begin(); it != ds.lower.end();) it = it->second > 0 ? std::next(it) : ds.lower.erase(it);
    return lower_corners(phi, ds);
  }

  void advect(FloatGrid& phi, const Vec3SGrid& velocity, double dtau, Interrupter& interrupter) {
    ScopedTimer timer(stats_, "advection");
    VdbInterrupter vdb(interrupter);
    using Field = openvdb::tools::DiscreteField<Vec3SGrid>;
    const Field field(velocity);
    openvdb::tools::LevelSetAdvection<FloatGrid, Field, VdbInterrupter> advection(phi, field, &vdb);
    advection.setSpatialScheme(spatial_scheme(options_.scheme));
    advection.setTemporalScheme(openvdb::math::TVD_RK2);
    advection.setTrackerSpatialScheme(openvdb::math::HJWENO5_BIAS);
    advection.setTrackerTemporalScheme(openvdb::math::TVD_RK1);
    // One renormalization pass per CFL step instead of OpenVDB's three: a sub-step moves the front by about
    // a voxel and the step's rebuild makes phi an exact distance again. Three took 36 s of hand.off's 99 s
    // flow, one 23 s, with the same leaves (docs/levelset.md, Decisions).
    advection.setNormCount(1);
    const std::size_t substeps = advection.advect(0.f, float(dtau));
    check_interrupt(interrupter, "levelset advection");
    stats_.add_count("advection_substeps", double(substeps));
  }

  // Keeps the voxel count across the domain within the resolution option (method notes, section 5).
  void resample(Interrupter& interrupter) {
    // The extent of the inside voxels (within a voxel of the front's extent). The active bounding box
    // minus the band overstates it by about a voxel, which coarsened the grid right after the first step
    // of every run; rebuilding a barely moved front on a coarser grid moves it inwards by up to 0.2
    // voxels, so the first two leaves crossed (measured on the solid torus).
    openvdb::CoordBBox inside;
    for (auto it = phi_->tree().cbeginValueOn(); it; ++it) {
      if (*it < 0.f) inside.expand(it.getCoord());
    }
    const openvdb::Coord span = inside.dim();
    const double across = inside.empty() ? 0.0 : double(std::max({span.x(), span.y(), span.z()}) - 1);
    if (across <= options_.resolution) return;
    ScopedTimer timer(stats_, "resampling");
    VdbInterrupter vdb(interrupter);
    const double h = phi_->voxelSize()[0] * across / (options_.coarsen_to * options_.resolution);
    const openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(h);
    const float hw = float(options_.band_half_width);
    phi_ = openvdb::tools::levelSetRebuild(*phi_, 0.f, hw, hw, xform.get(), &vdb);
    check_interrupt(interrupter, "levelset resampling");
    stats_.add_count("resamples", 1);
  }

  void extract() {
    ScopedTimer timer(stats_, "extraction");
    if (options_.extraction == SurfaceExtraction::MarchingTetrahedra) {
      std::vector<std::array<int, 3>> cubes;
      cubes.reserve(phi_->activeVoxelCount());
      for (auto it = phi_->tree().cbeginValueOn(); it; ++it) {
        const Coord c = it.getCoord();
        cubes.push_back({c.x(), c.y(), c.z()});
      }
      const FloatGrid::ConstAccessor acc = phi_->getConstAccessor();
      SurfaceMesh m = marching_tetrahedra(
          cubes, [&](int i, int j, int k) { return acc.getValue(Coord(i, j, k)); }, phi_->voxelSize()[0]);
      finish_surface(sign_ > 0 ? std::move(m) : invert_mesh(m));
      return;
    }
    // Inversion keeps an outward orientation outward (docs/architecture.md, Decisions).
    SurfaceMesh m = detail::volume_to_mesh(*phi_, 0.0, options_.mesh_adaptivity);
    finish_surface(sign_ > 0 ? std::move(m) : invert_mesh(m));
  }

  void finish_surface(SurfaceMesh m) {
    if (m.empty()) throw SolverError("levelset: the free surface vanished at step " + std::to_string(step_));
    stats_.counts["nonmanifold_edges"] = count_nonmanifold_edges(m);
    stats_.counts["band_voxels"] = double(phi_->activeVoxelCount());
    stats_.counts["voxel_size"] = phi_->voxelSize()[0];
    surface_ = std::move(m);
  }

  // Moves the flow to the inverted grid once that grid, at `resolution` voxels across the front's image,
  // is at least as fine in original coordinates everywhere on the front: its voxel h_inv maps to
  // h_inv |x|^2, largest at the front's farthest point. Late fronts are small and round about the source,
  // where the original grid is coarse and the inverted one is fine (method notes, section 8).
  void switch_when_resolved(Interrupter& interrupter) {
    double r_max = 0.0;
    for (const Vec3& v : surface_.vertices) r_max = std::max(r_max, 1.0 / v.norm());
    const BoundingBox b = bounding_box(surface_);
    const double h = (b.max - b.min).maxCoeff() / options_.resolution;
    if (h * r_max * r_max > original_h_) return;
    ScopedTimer timer(stats_, "grid_build");
    VdbInterrupter vdb(interrupter);
    input_ = refine_inverted(surface_, 0.1 * h);
    phi_ = detail::mesh_to_sdf(input_, h, options_.band_half_width, options_.band_half_width, vdb);
    check_interrupt(interrupter, "levelset grid build");
    if (!(phi_->getConstAccessor().getValue(Coord(0)) < 0.f)) {
      throw SolverError("levelset: the source is not inside the inverted front at step " + std::to_string(step_));
    }
    sign_ = 1;
    previous_ = Previous{};
    charges_.clear();
    contain_previous_ = true;
    stats_.counts["switch_step"] = step_;
  }

  LevelSetOptions options_;
  int sign_ = 1;              ///< -1 while the flow runs on the original-coordinates grid
  double original_h_ = 0.0;   ///< that grid's voxel size
  std::vector<Charge> charges_;  ///< the leaf's charges from the last original-coordinates solve
  bool contain_previous_ = false;
  FloatGrid::Ptr phi_;
  SurfaceMesh input_;
  SurfaceMesh surface_;
  Stats stats_;
  Previous previous_;
  SolverWorkspace workspace_;
  DenseDomain domain_;
  HarmonicPart solution_;
  int step_ = 0;
  std::size_t held_ = 0;  ///< points the genus test held in the current step
  /// What save() keeps. advance() replaces phi_ rather than writing into it, so the saved grid is shared.
  struct Saved {
    int sign = 1;
    double original_h = 0.0;
    std::vector<Charge> charges;
    bool contain_previous = false;
    FloatGrid::ConstPtr phi;
    SurfaceMesh input, surface;
    int step = 0;
    double switch_step = 0;
  };
  Saved saved_;
};

void check_options(const LevelSetOptions& o) {
  check_option_table("levelset", o);
  if (o.original_resolution > 0 && o.original_resolution < 16) {
    throw UsageError("levelset: --ls-original-resolution must be 0 (off) or at least 16");
  }
  if (o.potential_coarsening > o.band_half_width) {
    // A coarse lattice edge that crosses the front must have both ends in the band, or theta is wrong.
    throw UsageError("levelset: --ls-potential-coarsening may not exceed --ls-band");
  }
  spatial_scheme(o.scheme);
}

}  // namespace

std::unique_ptr<FlowBackend> make_levelset_backend(const LevelSetOptions& options) {
  check_options(options);
  openvdb::initialize();
  return std::make_unique<LevelSetBackend>(options);
}

}  // namespace foliate
