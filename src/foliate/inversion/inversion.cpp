#include "foliate/inversion/inversion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "foliate/core/errors.hpp"

namespace foliate {

Frame make_frame(const SurfaceMesh& mesh, const Vec3& center, const FrameOptions& options) {
  double r = 0.0;
  for (const Vec3& v : mesh.vertices) r = std::max(r, (v - center).norm());
  if (!(r > 0.0) || !std::isfinite(r)) throw InvalidInput("cannot build a frame: the mesh has no extent");
  if (!(options.margin > 1.0)) throw UsageError("frame margin must be greater than 1");
  return Frame{center, options.margin * r};
}

Eigen::Matrix3d invert_jacobian(const Vec3& x) {
  const double r2 = x.squaredNorm();
  return (Eigen::Matrix3d::Identity() - 2.0 * x * x.transpose() / r2) / r2;
}

SurfaceMesh invert_mesh(const SurfaceMesh& mesh) {
  SurfaceMesh out;
  out.vertices.reserve(mesh.vertices.size());
  for (const Vec3& v : mesh.vertices) {
    if (v.squaredNorm() == 0.0) throw InvalidInput("cannot invert a mesh through a vertex at the injection point");
    out.vertices.push_back(invert(v));
  }
  out.faces = mesh.faces;
  return out;
}

SurfaceMesh refine_inverted(const SurfaceMesh& inverted, double tolerance, int max_rounds) {
  if (!(tolerance > 0)) throw UsageError("refine_inverted: the tolerance must be positive");
  SurfaceMesh m = inverted;
  const auto edge = [](const Face& f, int k) {
    return std::make_pair(std::min(f[k], f[(k + 1) % 3]), std::max(f[k], f[(k + 1) % 3]));
  };
  for (int round = 0; round < max_rounds; ++round) {
    // The edge (a, b), a < b, to its midpoint vertex, for the edges that depart too far.
    std::map<std::pair<int, int>, int> mid;
    for (const Face& f : m.faces) {
      for (int k = 0; k < 3; ++k) {
        const auto [a, b] = edge(f, k);
        if (mid.count({a, b})) continue;
        const Vec3 exact = invert(0.5 * (invert(m.vertices[a]) + invert(m.vertices[b])));
        if ((exact - 0.5 * (m.vertices[a] + m.vertices[b])).norm() <= tolerance) continue;
        mid[{a, b}] = int(m.vertices.size());
        m.vertices.push_back(exact);
      }
    }
    if (mid.empty()) break;
    std::vector<Face> faces;
    faces.reserve(m.faces.size() * 2);
    for (const Face& f : m.faces) {
      std::array<int, 3> e{};  // midpoint of edge (f[k], f[k+1]) or -1
      int splits = 0;
      for (int k = 0; k < 3; ++k) {
        const auto it = mid.find(edge(f, k));
        e[k] = it == mid.end() ? -1 : it->second;
        splits += e[k] >= 0;
      }
      if (splits == 0) {
        faces.push_back(f);
      } else if (splits == 3) {
        faces.push_back({f[0], e[0], e[2]});
        faces.push_back({f[1], e[1], e[0]});
        faces.push_back({f[2], e[2], e[1]});
        faces.push_back({e[0], e[1], e[2]});
      } else {
        // Rotate so that edge 0 (f[r], f[r+1]) is split and, with two splits, edge 1 too.
        int r = 0;
        while (!(e[r] >= 0 && (splits == 1 || e[(r + 1) % 3] >= 0))) ++r;
        const int v0 = f[r], v1 = f[(r + 1) % 3], v2 = f[(r + 2) % 3], m01 = e[r];
        if (splits == 1) {
          faces.push_back({v0, m01, v2});
          faces.push_back({m01, v1, v2});
        } else {
          const int m12 = e[(r + 1) % 3];
          faces.push_back({v0, m01, m12});
          faces.push_back({m01, v1, m12});
          faces.push_back({v0, m12, v2});
        }
      }
    }
    m.faces = std::move(faces);
  }
  return m;
}

SurfaceMesh to_inverted(const SurfaceMesh& original, const Frame& frame) {
  SurfaceMesh n = original;
  for (Vec3& v : n.vertices) v = frame.normalize(v);
  return invert_mesh(n);
}

SurfaceMesh from_inverted(const SurfaceMesh& inverted, const Frame& frame) {
  SurfaceMesh out = invert_mesh(inverted);
  for (Vec3& v : out.vertices) v = frame.denormalize(v);
  return out;
}

Sphere invert_sphere(const Sphere& s) {
  const double d = s.center.squaredNorm() - s.radius * s.radius;
  if (d == 0.0) throw InvalidInput("a sphere through the origin inverts to a plane");
  return Sphere{s.center / d, s.radius / std::abs(d)};
}

}  // namespace foliate
