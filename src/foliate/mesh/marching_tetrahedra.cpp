#include "foliate/mesh/marching_tetrahedra.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace foliate {
namespace {

using Point = std::array<long, 3>;  // lattice coordinates, doubled where midpoints are needed

// The six Kuhn tetrahedra of the unit cube, as corner bit masks (bit 0 = x, 1 = y, 2 = z): the paths
// 0 -> e_a -> e_a + e_b -> (1, 1, 1) over the permutations (a, b, c). The decomposition is the same in
// every cube, so neighbouring cubes share their face triangulations and the surface is watertight.
constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};

std::uint64_t point_key(const Point& p) {
  constexpr long kOffset = 1L << 20;  // lattice indices within +-2^20 (OpenVDB grids here are far smaller)
  return (std::uint64_t(p[0] + kOffset) << 42) | (std::uint64_t(p[1] + kOffset) << 21) |
         std::uint64_t(p[2] + kOffset);
}

struct EdgeKey {
  std::uint64_t a, b;
  bool operator==(const EdgeKey& o) const { return a == o.a && b == o.b; }
};
struct EdgeHash {
  std::size_t operator()(const EdgeKey& k) const { return std::hash<std::uint64_t>()(k.a * 0x9E3779B97F4A7C15ULL ^ k.b); }
};

long dot(const Point& u, const Point& v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; }
Point sub(const Point& u, const Point& v) { return {u[0] - v[0], u[1] - v[1], u[2] - v[2]}; }
Point add(const Point& u, const Point& v) { return {u[0] + v[0], u[1] + v[1], u[2] + v[2]}; }
Point cross(const Point& u, const Point& v) {
  return {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
}

class Extractor {
 public:
  Extractor(const std::function<float(int, int, int)>& value, double h) : value_(value), h_(h) {}

  void cube(const std::array<int, 3>& c) {
    Point p[8];
    float f[8];
    bool any_in = false, any_out = false;
    for (int k = 0; k < 8; ++k) {
      p[k] = {long(c[0] + (k & 1)), long(c[1] + ((k >> 1) & 1)), long(c[2] + ((k >> 2) & 1))};
      f[k] = value_(int(p[k][0]), int(p[k][1]), int(p[k][2]));
      (f[k] < 0.f ? any_in : any_out) = true;
    }
    if (!any_in || !any_out) return;
    for (const auto& t : kTets) tet(p, f, t);
  }

  SurfaceMesh take() { return std::move(mesh_); }

 private:
  // The vertex on the lattice edge from inside point i (f < 0) to outside point o (f >= 0): the zero of
  // the linear interpolant, shared by every tetrahedron that has this edge.
  int vertex(const Point& i, float fi, const Point& o, float fo) {
    const std::uint64_t ki = point_key(i), ko = point_key(o);
    const EdgeKey key{std::min(ki, ko), std::max(ki, ko)};
    const auto [it, inserted] = index_.try_emplace(key, int(mesh_.vertices.size()));
    if (inserted) {
      const double t = double(fi) / (double(fi) - double(fo));  // in (0, 1]
      mesh_.vertices.push_back(h_ * Vec3(i[0] + t * (o[0] - i[0]), i[1] + t * (o[1] - i[1]), i[2] + t * (o[2] - i[2])));
    }
    return it->second;
  }

  // Appends the polygon `ring` (vertex indices, cyclic) with `mid` the doubled lattice midpoints of its
  // edges, reversed if needed so that its normal points from the inside corners towards the outside ones.
  // The orientation is decided on the midpoint polygon (exact integers; it never degenerates) rather
  // than on the interpolated one, which collapses when a sample is exactly 0; both separate the same
  // corners, so they are oriented alike.
  void polygon(std::array<int, 4> ring, std::array<Point, 4> mid, int n, const Point& towards_outside) {
    const Point normal = n == 3 ? cross(sub(mid[1], mid[0]), sub(mid[2], mid[0]))
                                : cross(sub(mid[2], mid[0]), sub(mid[3], mid[1]));
    if (dot(normal, towards_outside) < 0) std::swap(ring[1], ring[n - 1]);
    mesh_.faces.push_back({ring[0], ring[1], ring[2]});
    if (n == 4) mesh_.faces.push_back({ring[0], ring[2], ring[3]});
  }

  void tet(const Point* p, const float* f, const int* t) {
    int in[4], out[4], ni = 0, no = 0;
    for (int k = 0; k < 4; ++k) (f[t[k]] < 0.f ? in[ni++] : out[no++]) = t[k];
    if (ni == 0 || no == 0) return;
    Point in_sum{0, 0, 0}, out_sum{0, 0, 0};
    for (int k = 0; k < ni; ++k) in_sum = add(in_sum, p[in[k]]);
    for (int k = 0; k < no; ++k) out_sum = add(out_sum, p[out[k]]);
    // ni * no * (mean outside - mean inside), in integers.
    const Point towards_outside = sub({out_sum[0] * ni, out_sum[1] * ni, out_sum[2] * ni},
                                      {in_sum[0] * no, in_sum[1] * no, in_sum[2] * no});
    auto edge = [&](int a, int b) { return vertex(p[a], f[a], p[b], f[b]); };
    auto mid = [&](int a, int b) { return add(p[a], p[b]); };
    if (ni == 1 || no == 1) {
      // One corner on its own side: a triangle across its three edges.
      const int lone = ni == 1 ? in[0] : out[0];
      const int* others = ni == 1 ? out : in;
      std::array<int, 4> ring{};
      std::array<Point, 4> m{};
      for (int k = 0; k < 3; ++k) {
        const int a = ni == 1 ? lone : others[k], b = ni == 1 ? others[k] : lone;
        ring[k] = edge(a, b);
        m[k] = mid(a, b);
      }
      polygon(ring, m, 3, towards_outside);
    } else {
      // Two and two: the quad across the edges in0-out0, in0-out1, in1-out1, in1-out0 (cyclic).
      const int a = in[0], b = in[1], c = out[0], d = out[1];
      polygon({edge(a, c), edge(a, d), edge(b, d), edge(b, c)}, {mid(a, c), mid(a, d), mid(b, d), mid(b, c)}, 4,
              towards_outside);
    }
  }

  const std::function<float(int, int, int)>& value_;
  double h_;
  SurfaceMesh mesh_;
  std::unordered_map<EdgeKey, int, EdgeHash> index_;
};

}  // namespace

double kuhn_interpolate(const std::function<float(int, int, int)>& value, const Vec3& x) {
  const int i = int(std::floor(x.x())), j = int(std::floor(x.y())), k = int(std::floor(x.z()));
  const double t[3] = {x.x() - i, x.y() - j, x.z() - k};
  // The tetrahedron 0 -> e_a -> e_a + e_b -> (1, 1, 1) with t_a >= t_b >= t_c contains x; its barycentric
  // coordinates are 1 - t_a, t_a - t_b, t_b - t_c, t_c.
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int a, int b) { return t[a] > t[b]; });
  int corner[3] = {i, j, k};
  double f = (1.0 - t[order[0]]) * value(corner[0], corner[1], corner[2]);
  for (int m = 0; m < 3; ++m) {
    ++corner[order[m]];
    const double w = t[order[m]] - (m < 2 ? t[order[m + 1]] : 0.0);
    f += w * value(corner[0], corner[1], corner[2]);
  }
  return f;
}

void for_each_kuhn_piece(const std::array<Vec3, 3>& t,
                         const std::function<void(const std::array<std::array<int, 3>, 4>& corners,
                                                  const std::vector<Vec3>& polygon)>& visit) {
  const Vec3 lo = t[0].cwiseMin(t[1]).cwiseMin(t[2]), hi = t[0].cwiseMax(t[1]).cwiseMax(t[2]);
  const Vec3 normal = (t[1] - t[0]).cross(t[2] - t[0]);
  if (!(normal.squaredNorm() > 0)) return;
  // Keeps the part of `poly` where g(x) >= 0, g affine (Sutherland-Hodgman against one plane).
  const auto clip = [](const std::vector<Vec3>& poly, const auto& g) {
    std::vector<Vec3> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Vec3& a = poly[i];
      const Vec3& b = poly[(i + 1) % poly.size()];
      const double ga = g(a), gb = g(b);
      if (ga >= 0) out.push_back(a);
      if ((ga < 0) != (gb < 0)) out.push_back(a + (ga / (ga - gb)) * (b - a));
    }
    return out;
  };
  std::vector<Vec3> cube_piece, piece;
  for (int k = int(std::floor(lo.z())); k <= int(std::floor(hi.z())); ++k)
    for (int j = int(std::floor(lo.y())); j <= int(std::floor(hi.y())); ++j)
      for (int i = int(std::floor(lo.x())); i <= int(std::floor(hi.x())); ++i) {
        const Vec3 base(i, j, k);
        // The triangle's plane passes through the cube only if it separates some corners.
        const double centre = normal.dot(base + Vec3::Constant(0.5) - t[0]);
        if (std::abs(centre) > 0.5 * normal.cwiseAbs().sum()) continue;
        cube_piece.assign(t.begin(), t.end());
        for (int axis = 0; axis < 3 && !cube_piece.empty(); ++axis) {
          cube_piece = clip(cube_piece, [&](const Vec3& x) { return x[axis] - base[axis]; });
          if (cube_piece.empty()) break;
          cube_piece = clip(cube_piece, [&](const Vec3& x) { return base[axis] + 1 - x[axis]; });
        }
        if (cube_piece.size() < 3) continue;
        // The tetrahedron of the permutation (a, b, c) is 1 >= t_a >= t_b >= t_c >= 0 in the cube.
        for (const auto& tet : kTets) {
          int order[3];
          for (int m = 0; m < 3; ++m) {
            const int step = tet[m + 1] ^ tet[m];
            order[m] = step == 1 ? 0 : step == 2 ? 1 : 2;
          }
          piece = cube_piece;
          for (int m = 0; m < 2 && piece.size() >= 3; ++m) {
            const int a = order[m], b = order[m + 1];
            piece = clip(piece, [&](const Vec3& x) { return (x[a] - base[a]) - (x[b] - base[b]); });
          }
          if (piece.size() < 3) continue;
          std::array<std::array<int, 3>, 4> corners;
          for (int m = 0; m < 4; ++m) corners[m] = {i + (tet[m] & 1), j + ((tet[m] >> 1) & 1), k + ((tet[m] >> 2) & 1)};
          visit(corners, piece);
        }
      }
}

std::array<double, 4> kuhn_barycentric(const std::array<std::array<int, 3>, 4>& corners, const Vec3& x) {
  // The weights are the drops of x's offsets from corners[0] along the path's axes (kuhn_interpolate).
  std::array<double, 4> lambda;
  double previous = 1.0;
  for (int m = 0; m < 3; ++m) {
    int axis = 0;
    while (corners[m + 1][axis] == corners[m][axis]) ++axis;
    const double offset = x[axis] - corners[0][axis];
    lambda[m] = previous - offset;
    previous = offset;
  }
  lambda[3] = previous;
  return lambda;
}

std::array<int, 3> kuhn_neighbour(int k) {
  const int m = k % 7 + 1, s = k < 7 ? 1 : -1;
  return {s * (m & 1), s * ((m >> 1) & 1), s * ((m >> 2) & 1)};
}

namespace {

// Neighbours a, b share a link edge when b - a is itself a neighbour (the triangulation is a flag complex:
// pairwise neighbours span a simplex). Returns the number of pieces the members of `mask` form.
int count_link_pieces(unsigned mask) {
  static const std::array<std::uint16_t, 14> adjacent = [] {
    std::array<std::uint16_t, 14> a{};
    for (int i = 0; i < 14; ++i)
      for (int j = 0; j < 14; ++j) {
        const auto u = kuhn_neighbour(i), v = kuhn_neighbour(j);
        const int d[3] = {v[0] - u[0], v[1] - u[1], v[2] - u[2]};
        const bool up = d[0] >= 0 && d[1] >= 0 && d[2] >= 0 && d[0] <= 1 && d[1] <= 1 && d[2] <= 1;
        const bool down = d[0] <= 0 && d[1] <= 0 && d[2] <= 0 && d[0] >= -1 && d[1] >= -1 && d[2] >= -1;
        if (i != j && (up || down)) a[i] |= std::uint16_t(1u << j);
      }
    return a;
  }();
  int pieces = 0;
  for (unsigned left = mask; left; ++pieces) {
    unsigned front = left & (~left + 1);  // the lowest member left: grow its piece within the mask
    unsigned grown = 0;
    while (front) {
      grown |= front;
      unsigned next = 0;
      for (int k = 0; k < 14; ++k)
        if (front & (1u << k)) next |= adjacent[k];
      front = next & left & ~grown;
    }
    left &= ~grown;
  }
  return pieces;
}

}  // namespace

int kuhn_link_components(std::uint16_t mask) {
  // Tabulated once for all 2^14 masks: the genus test asks it for every voxel the front passes.
  static const std::vector<std::uint8_t> table = [] {
    std::vector<std::uint8_t> t(1u << 14);
    for (unsigned m = 0; m < t.size(); ++m) {
      t[m] = std::uint8_t(count_link_pieces(m));
    }
    return t;
  }();
  return table[mask & 0x3FFF];
}

SurfaceMesh marching_tetrahedra(const std::vector<std::array<int, 3>>& cubes,
                                const std::function<float(int, int, int)>& value, double h) {
  Extractor x(value, h);
  for (const auto& c : cubes) x.cube(c);
  return x.take();
}

}  // namespace foliate
