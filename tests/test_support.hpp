#pragma once
// Helpers shared by the tests: a cube built in code, where the real meshes are, a scratch folder, and a check
// that a stage answers an interrupt at any moment.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "foliate/core/errors.hpp"
#include "foliate/core/progress.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate::test {

/// The cube [-s, s]^3, outward. With `centres`, every face is fanned from a vertex at its centre (4 triangles
/// a face) and the top one (+z) sits `dent` below the face, so the surface has an inward spike; otherwise 2
/// triangles a face.
inline SurfaceMesh make_cube(double s, bool centres = false, double dent = 0.0) {
  SurfaceMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.push_back(s * Vec3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  // Corners of each face, counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    if (!centres) {
      m.faces.push_back({q[0], q[1], q[2]});
      m.faces.push_back({q[0], q[2], q[3]});
      continue;
    }
    Vec3 c = 0.25 * (m.vertices[q[0]] + m.vertices[q[1]] + m.vertices[q[2]] + m.vertices[q[3]]);
    if (c.z() > 0.5 * s) c.z() -= dent;
    const int k = int(m.vertices.size());
    m.vertices.push_back(c);
    for (int e = 0; e < 4; ++e) m.faces.push_back({q[e], q[(e + 1) % 4], k});
  }
  return m;
}

/// `m` rotated by `angle` about z: nested shapes with different triangulations.
inline SurfaceMesh rotated(SurfaceMesh m, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  for (Vec3& p : m.vertices) p = Vec3(c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z());
  return m;
}

/// A six-chart UV atlas of `m`: each face in the chart of its normal's largest axis and sign, its corners
/// projected onto that axis's plane and placed in the chart's cell of a 3 x 2 atlas (within the cell for a
/// surface inside [-0.5, 0.5]^3). The chart borders are seams, where a vertex has one UV per chart.
inline TextureCoords chart_atlas(const SurfaceMesh& m) {
  TextureCoords uv;
  std::map<std::pair<int, int>, int> corner_uv;  // (vertex, chart) -> uv index
  for (const Face& f : m.faces) {
    const Vec3 n = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    const int chart = 2 * axis + (n[axis] > 0 ? 1 : 0);
    std::array<int, 3> t{};
    for (int j = 0; j < 3; ++j) {
      const auto [it, added] = corner_uv.try_emplace({f[j], chart}, int(uv.uv.size()));
      if (added) {
        const Vec3& p = m.vertices[f[j]];
        const double a = p[(axis + 1) % 3] + 0.5, b = p[(axis + 2) % 3] + 0.5;
        uv.uv.emplace_back((chart % 3 + a) / 3.0, (chart / 3 + b) / 2.0);
      }
      t[j] = it->second;
    }
    uv.face.push_back(t);
  }
  return uv;
}

/// Path of a real CGAL mesh unpacked by scripts/setup (data/meshes/NAME).
/// Fails the test with a message naming scripts/setup when the meshes are not there.
inline std::filesystem::path real_mesh(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(FOLIATE_DATA_DIR) / "meshes" / name;
  INFO(p.string() << " is missing: scripts/setup unpacks the real meshes into data/meshes/");
  REQUIRE(std::filesystem::is_regular_file(p));
  return p;
}

/// A fresh empty scratch folder for one test.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::path(FOLIATE_TEST_TMP) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The whole content of a file (the test fails when it cannot be opened).
inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// An interrupter that counts its polls and asks to stop from the `stop_at`-th on (never when -1), so that the
/// moment of the request is the same on every machine.
struct CountingInterrupter : Interrupter {
  explicit CountingInterrupter(long stop_at = -1) : stop_at(stop_at) {}
  long polls = 0, stop_at;
  std::chrono::steady_clock::time_point asked;
  bool wasInterrupted(int) override {
    if (++polls == stop_at) asked = std::chrono::steady_clock::now();
    return stop_at > 0 && polls >= stop_at;
  }
};

/// `work(interrupter)` polls at least `min_polls` times when left to finish, and an interrupt asked at 5, 30,
/// 60 and 90 % of those polls makes it throw Interrupted within a second.
template <class Work>
void check_answers_interrupts(Work work, long min_polls) {
  CountingInterrupter all;
  work(all);
  INFO(all.polls << " polls in all");
  REQUIRE(all.polls >= min_polls);
  for (double at : {0.05, 0.3, 0.6, 0.9}) {
    CountingInterrupter c;
    c.stop_at = long(at * double(all.polls));
    CHECK_THROWS_AS(work(c), Interrupted);
    const double late = std::chrono::duration<double>(std::chrono::steady_clock::now() - c.asked).count();
    INFO("asked at poll " << c.stop_at << ", answered " << late << " s later");
    CHECK(late < 1.0);
  }
}

}  // namespace foliate::test
