#include "foliate/mesh/shapes.hpp"

#include <cmath>
#include <algorithm>
#include <array>
#include <map>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/marching_tetrahedra.hpp"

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

SurfaceMesh make_implicit_surface(const std::function<double(const Vec3&)>& f, const Vec3& lo, const Vec3& hi,
                                  double h) {
  if (!(h > 0) || !((hi - lo).minCoeff() > 2 * h)) throw UsageError("implicit surface: the box must span more than 2 h");
  // Two layers of samples outside the box on every side, so that the surface stays off the lattice's rim.
  const std::array<int, 3> n{int(std::ceil((hi - lo).x() / h)) + 5, int(std::ceil((hi - lo).y() / h)) + 5,
                             int(std::ceil((hi - lo).z() / h)) + 5};
  const Vec3 origin = lo - Vec3::Constant(2 * h);
  std::vector<float> sample(std::size_t(n[0]) * n[1] * n[2]);
  auto index = [&](int i, int j, int k) { return (std::size_t(k) * n[1] + j) * n[0] + i; };
  for (int k = 0; k < n[2]; ++k) {
    for (int j = 0; j < n[1]; ++j) {
      for (int i = 0; i < n[0]; ++i) {
        const double v = f(origin + h * Vec3(i, j, k));
        sample[index(i, j, k)] = float(std::abs(v) < 0.2 * h ? (v < 0 ? -0.2 * h : 0.2 * h) : v);
      }
    }
  }
  std::vector<std::array<int, 3>> cubes;
  for (int k = 0; k + 1 < n[2]; ++k) {
    for (int j = 0; j + 1 < n[1]; ++j) {
      for (int i = 0; i + 1 < n[0]; ++i) {
        bool inside = false, outside = false;
        for (int c = 0; c < 8; ++c) {
          (sample[index(i + (c & 1), j + (c >> 1 & 1), k + (c >> 2))] < 0 ? inside : outside) = true;
        }
        if (inside && outside) cubes.push_back({i, j, k});
      }
    }
  }
  SurfaceMesh m = marching_tetrahedra(
      cubes, [&](int i, int j, int k) { return sample[index(i, j, k)]; }, h);
  for (Vec3& p : m.vertices) p += origin;
  std::vector<std::vector<int>> ring(m.vertices.size());
  for (const Face& t : m.faces) {
    for (int e = 0; e < 3; ++e) ring[t[e]].push_back(t[(e + 1) % 3]);
  }
  const double d = 1e-4 * h;
  for (int round = 0; round < 3; ++round) {
    std::vector<Vec3> moved = m.vertices;
    for (std::size_t v = 0; v < moved.size(); ++v) {
      if (ring[v].empty()) continue;
      Vec3 c = Vec3::Zero();
      for (int w : ring[v]) c += m.vertices[w];
      Vec3 p = c / double(ring[v].size());
      const double value = f(p);
      const Vec3 grad((f(p + Vec3(d, 0, 0)) - value) / d, (f(p + Vec3(0, d, 0)) - value) / d,
                      (f(p + Vec3(0, 0, d)) - value) / d);
      if (grad.squaredNorm() > 0) p -= value * grad / grad.squaredNorm();
      moved[v] = p;
    }
    m.vertices = std::move(moved);
  }
  return m;
}

namespace {

/// max(a, b) rounded over a width k (the polynomial smooth maximum): equal to max(a, b) where |a - b| >= k.
double smooth_max(double a, double b, double k) {
  const double t = std::clamp(0.5 + 0.5 * (a - b) / k, 0.0, 1.0);
  return b + (a - b) * t + k * t * (1.0 - t);
}

}  // namespace

SurfaceMesh make_holed_plate(const Vec3& half, const std::vector<PlateHole>& holes, double h) {
  const double c = half.z();
  auto f = [&](const Vec3& p) {
    // The rounded box: the distance to the box shrunk by c, minus c.
    const Vec3 q = p.cwiseAbs() - (half - Vec3::Constant(c));
    double v = q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - c;
    for (const PlateHole& hole : holes) {
      v = smooth_max(v, hole.radius - std::hypot(p.x() - hole.x, p.y() - hole.y), 0.5 * c);
    }
    return v;
  };
  return make_implicit_surface(f, -half, half, h);
}

SurfaceMesh make_double_torus(double major, double minor, double h) {
  auto tube = [&](const Vec3& p, double cx) {
    return std::hypot(std::hypot(p.x() - cx, p.y()) - major, p.z()) - minor;
  };
  auto f = [&](const Vec3& p) { return -smooth_max(-tube(p, -major), -tube(p, major), minor); };
  const Vec3 half(2 * major + 1.5 * minor, major + 1.5 * minor, 1.5 * minor);  // with the fused part's bulge
  return make_implicit_surface(f, -half, half, h);
}

SurfaceMesh make_limbs_shape(double body, double limb, double reach, double h) {
  std::vector<Vec3> tips;
  for (int i = 0; i < 3; ++i) {
    const double a = 2.0 * M_PI * i / 3, tilt = (i == 1 ? 20.0 : -20.0) * M_PI / 180;
    tips.push_back(reach * Vec3(std::cos(a) * std::cos(tilt), std::sin(a) * std::cos(tilt), std::sin(tilt)));
  }
  auto f = [&](const Vec3& p) {
    double v = p.norm() - body;
    for (const Vec3& tip : tips) {
      const double s = std::clamp(p.dot(tip) / tip.squaredNorm(), 0.0, 1.0);
      v = -smooth_max(-v, -((p - s * tip).norm() - limb), limb);
    }
    return v;
  };
  const Vec3 half = Vec3::Constant(reach + 2 * limb);
  return make_implicit_surface(f, -half, half, h);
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

std::optional<SurfaceMesh> builtin_shape(const std::string& name) {
  if (name == "default") return make_default_shape();
  if (name == "sphere") return make_sphere(0.5, 5, Vec3(0.1, 0.05, 0.0));
  if (name == "bumpy") return make_harmonic_sphere(0.5, 3, 0.25, 5);
  if (name == "torus") return make_torus(0.5, 0.2, 128, 48);
  // Limbs 0.1 thick reaching 0.95 from a body of radius 0.3: 9 edges around a limb.
  if (name == "limbs") return make_limbs_shape(0.3, 0.05, 0.95, 0.035);
  // Edges of 3.5 % to 4.5 % of the size: 7.5k to 9k faces, and 7 or more edges around the smallest hole.
  if (name == "double-torus") return make_double_torus(0.25, 0.1, 0.045);
  if (name == "plate3") {
    return make_holed_plate(Vec3(0.5, 0.3, 0.06), {{-0.28, 0, 0.12}, {0.02, 0.04, 0.09}, {0.28, -0.05, 0.06}}, 0.035);
  }
  if (name == "plate4") {
    return make_holed_plate(Vec3(0.5, 0.5, 0.06),
                            {{-0.22, -0.22, 0.14}, {0.22, -0.22, 0.1}, {-0.22, 0.22, 0.075}, {0.22, 0.22, 0.05}},
                            0.045);
  }
  if (name == "plate5") {
    return make_holed_plate(Vec3(0.5, 0.5, 0.06),
                            {{-0.25, -0.25, 0.13}, {0.25, -0.25, 0.1}, {-0.25, 0.25, 0.08}, {0.25, 0.25, 0.065},
                             {0.0, 0.0, 0.05}},
                            0.045);
  }
  return std::nullopt;
}

std::vector<std::string> builtin_shape_names() {
  return {"default", "sphere", "bumpy", "torus", "limbs", "double-torus", "plate3", "plate4", "plate5"};
}

}  // namespace foliate
