#include "foliate/mesh/shapes.hpp"

#include <cmath>
#include <algorithm>
#include <map>

namespace foliate {
namespace {

SurfaceMesh unit_icosphere(int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  SurfaceMesh m;
  m.vertices = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  m.faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
             {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (Vec3& v : m.vertices) v.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      m.vertices.push_back((m.vertices[a] + m.vertices[b]).normalized());
      return midpoint[key] = int(m.vertices.size()) - 1;
    };
    std::vector<Face> faces;
    faces.reserve(m.faces.size() * 4);
    for (const Face& f : m.faces) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      faces.push_back({f[0], ab, ca});
      faces.push_back({f[1], bc, ab});
      faces.push_back({f[2], ca, bc});
      faces.push_back({ab, bc, ca});
    }
    m.faces = std::move(faces);
  }
  return m;
}

double legendre(int l, double x) {
  double p0 = 1.0, p1 = x;
  if (l == 0) return p0;
  for (int k = 2; k <= l; ++k) {
    const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
    p0 = p1;
    p1 = p2;
  }
  return p1;
}

}  // namespace

SurfaceMesh make_sphere(double radius, int subdivisions, const Vec3& center) {
  SurfaceMesh m = unit_icosphere(subdivisions);
  for (Vec3& v : m.vertices) v = center + radius * v;
  return m;
}

SurfaceMesh make_ellipsoid(const Vec3& radii, int subdivisions, const Vec3& center) {
  SurfaceMesh m = unit_icosphere(subdivisions);
  for (Vec3& v : m.vertices) v = center + radii.cwiseProduct(v);
  return m;
}

SurfaceMesh make_harmonic_sphere(double radius, int degree, double amplitude, int subdivisions) {
  SurfaceMesh m = unit_icosphere(subdivisions);
  for (Vec3& v : m.vertices) v *= radius * (1.0 + amplitude * legendre(degree, v.z()));
  return m;
}

SurfaceMesh make_torus(double major, double minor, int nu, int nv, const Vec3& center) {
  SurfaceMesh m;
  for (int i = 0; i < nu; ++i) {
    const double u = 2.0 * M_PI * i / nu;
    for (int j = 0; j < nv; ++j) {
      const double v = 2.0 * M_PI * j / nv;
      m.vertices.push_back(center + Vec3((major + minor * std::cos(v)) * std::cos(u),
                                         (major + minor * std::cos(v)) * std::sin(u), minor * std::sin(v)));
    }
  }
  auto id = [&](int i, int j) { return ((i + nu) % nu) * nv + (j + nv) % nv; };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      // Orientation: d/du x d/dv points outward from the tube.
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

SurfaceMesh make_dumbbell(double bulb, double separation, double neck, int rings, int segments) {
  const double pole = separation + bulb;
  auto profile = [&](double z) {
    const double s1 = std::sqrt(std::max(0.0, bulb * bulb - (z + separation) * (z + separation)));
    const double s2 = std::sqrt(std::max(0.0, bulb * bulb - (z - separation) * (z - separation)));
    const double n = std::abs(z) <= separation ? neck : 0.0;
    return std::pow(std::pow(s1, 8) + std::pow(s2, 8) + std::pow(n, 8), 1.0 / 8);
  };
  SurfaceMesh m;
  m.vertices.push_back(Vec3(0, 0, -pole));
  for (int i = 1; i < rings; ++i) {
    const double z = -pole * std::cos(M_PI * i / rings);
    const double r = profile(z);
    for (int j = 0; j < segments; ++j) {
      const double a = 2.0 * M_PI * j / segments;
      m.vertices.push_back(Vec3(r * std::cos(a), r * std::sin(a), z));
    }
  }
  m.vertices.push_back(Vec3(0, 0, pole));
  const int top = int(m.vertices.size()) - 1, last = 1 + (rings - 2) * segments;
  auto id = [&](int ring, int j) { return 1 + ring * segments + (j + segments) % segments; };
  for (int j = 0; j < segments; ++j) {
    // Orientation: outward, as for a sphere meshed from its south pole up.
    m.faces.push_back({0, id(0, j + 1), id(0, j)});
    for (int i = 0; i + 2 < rings; ++i) {
      m.faces.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
    m.faces.push_back({last + j, last + (j + 1) % segments, top});
  }
  return m;
}

SurfaceMesh make_default_shape(int subdivisions) {
  SurfaceMesh m = unit_icosphere(subdivisions);
  // Smooth Gaussian bumps (positive) and dents (negative) on the unit sphere; amplitudes stay well
  // inside (-1, 1) so the radius stays positive and the solid stays star-shaped about the origin.
  struct Bump {
    Vec3 dir;
    double amplitude, width;
  };
  const Bump bumps[] = {{Vec3(1, 0.2, 0.1).normalized(), 0.55, 0.35},
                        {Vec3(-0.5, 0.8, 0.3).normalized(), 0.45, 0.30},
                        {Vec3(-0.3, -0.6, 0.75).normalized(), 0.40, 0.28},
                        {Vec3(0.1, -0.3, -1).normalized(), -0.35, 0.40},
                        {Vec3(-0.9, -0.3, -0.2).normalized(), -0.25, 0.30}};
  for (Vec3& v : m.vertices) {
    double r = 1.0;
    for (const Bump& b : bumps) {
      const double angle = std::acos(std::clamp(v.dot(b.dir), -1.0, 1.0));
      r += b.amplitude * std::exp(-(angle * angle) / (2 * b.width * b.width));
    }
    v *= 0.5 * r;
  }
  return m;
}

}  // namespace foliate
