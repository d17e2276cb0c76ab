#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "foliate/core/errors.hpp"
#include "foliate/core/stats.hpp"
#include "foliate/input/io.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "test_support.hpp"

using namespace foliate;
namespace fs = std::filesystem;

namespace {

fs::path write_bytes(const fs::path& path, const std::string& bytes) {
  // Remove first: ext4 flushes a file truncated and rewritten in place on close, which costs ms each.
  fs::remove(path);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

template <class T>
void put(std::string& s, T v, bool big_endian = false) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

/// Reads `path` expecting exception type E; checks the message is one line naming the file and containing
/// `fragment`. (How fast the rejection is, benchmarks measure; the lying-header cases check the memory.)
template <class E>
std::string expect_error(const fs::path& path, const std::string& fragment) {
  std::string message;
  try {
    read_mesh(path);
    FAIL("no exception for " << path);
  } catch (const E& e) {
    message = e.what();
  }
  INFO(message);
  CHECK(message.find('\n') == std::string::npos);
  CHECK(message.find(path.string()) != std::string::npos);
  CHECK(message.find(fragment) != std::string::npos);
  return message;
}

std::string binary_stl(const std::vector<std::array<Vec3, 3>>& triangles, std::uint32_t declared) {
  std::string s(80, ' ');
  put(s, declared);
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) put(s, 0.0f);
    for (const Vec3& p : t) {
      for (int k = 0; k < 3; ++k) put(s, float(p[k]));
    }
    put(s, std::uint16_t(0));
  }
  return s;
}

const char* tetra_off = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

void require_same(const SurfaceMesh& a, const SurfaceMesh& b, double tol) {
  REQUIRE(a.vertices.size() == b.vertices.size());
  REQUIRE(a.faces.size() == b.faces.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i) {
    REQUIRE((a.vertices[i] - b.vertices[i]).norm() <= tol);
  }
  for (std::size_t i = 0; i < a.faces.size(); ++i) REQUIRE(a.faces[i] == b.faces[i]);
}

}  // namespace

TEST_CASE("round trip through every format keeps geometry and faces", "[mesh][io]") {
  const fs::path dir = test::scratch_dir("io_round_trip");
  // Coordinates that are not short decimals, so the text writers must print round-trip digits.
  const SurfaceMesh sphere = make_sphere(1.0 / 3.0, 3, Vec3(0.1, -2.0 / 7.0, 1e-3));
  for (const char* name : {"s.ply", "s.obj", "s.off", "S.OFF", "s.Ply"}) {
    write_mesh(dir / name, sphere);
    require_same(read_mesh(dir / name), sphere, 0.0);
  }
  // STL stores a float32 soup: the reader merges equal positions back into the same connected mesh.
  write_mesh(dir / "s.stl", sphere);
  const SurfaceMesh back = read_mesh(dir / "s.stl");
  REQUIRE(connected_components(back) == 1);
  REQUIRE(genus(back) == 0);
  REQUIRE(back.vertices.size() == sphere.vertices.size());
  REQUIRE(back.faces.size() == sphere.faces.size());
  for (std::size_t i = 0; i < sphere.faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      // float32 rounding: 6e-8 relative of |x| < 0.5, under 1e-7 for all three coordinates.
      REQUIRE((back.vertices[back.faces[i][k]] - sphere.vertices[sphere.faces[i][k]]).norm() < 1e-7);
    }
  }
  // 1e-7 / 1e-6: binary STL rounds coordinates to float32 (6e-8 relative, |x| < 0.5 here).
  REQUIRE(enclosed_volume(back) == Approx(enclosed_volume(sphere)).epsilon(1e-6));
  // Writing is atomic: no temporary files stay behind.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) files += entry.is_regular_file();
  REQUIRE(files == 6);
}

TEST_CASE("OBJ texture coordinates and materials round trip", "[mesh][io]") {
  const fs::path dir = test::scratch_dir("io_obj_uv");
  const SurfaceMesh m = make_sphere(1.0, 1);
  TextureCoords uv;
  for (const Vec3& p : m.vertices) uv.uv.emplace_back(std::atan2(p.y(), p.x()), p.z());
  uv.face = m.faces;
  uv.material_library = "shape.mtl";
  uv.material = "skin";
  write_mesh(dir / "m.obj", m, &uv);
  TextureCoords back_uv;
  const SurfaceMesh back = read_mesh(dir / "m.obj", &back_uv);
  require_same(back, m, 0.0);
  REQUIRE(back_uv.uv == uv.uv);
  REQUIRE(back_uv.face == uv.face);
  REQUIRE(back_uv.material_library == "shape.mtl");
  REQUIRE(back_uv.material == "skin");
  uv.face.pop_back();
  REQUIRE_THROWS_AS(write_mesh(dir / "bad.obj", m, &uv), UsageError);
}

TEST_CASE("hand-written files: polygons, relative OBJ indices, PLY variants, ASCII STL", "[mesh][io]") {
  const fs::path dir = test::scratch_dir("io_variants");
  // A unit cube as quads: fan triangulation gives 12 triangles, closed and genus 0.
  const std::string cube_v = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n";
  const std::string cube_obj =
      "# cube\nmtllib c.mtl\n" + cube_v +
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\ng cube\nusemtl red\n"
      "f 1/1 4/2 3/3 2/4\nf 5/1/1 6/2/1 7/3/1 8/4/1\n"
      "f -8/1 -7/2 -3/3 -4/4\nf 2/1 3/2 7/3 6/4\nf 3/1 4/2 8/3 7/4\nf 4/1 1/2 5/3 8/4\n";
  TextureCoords uv;
  const SurfaceMesh cube = read_mesh(write_bytes(dir / "cube.obj", cube_obj), &uv);
  REQUIRE(cube.vertices.size() == 8);
  REQUIRE(cube.faces.size() == 12);
  REQUIRE(genus(cube) == 0);
  REQUIRE(enclosed_volume(cube) == Approx(1.0));
  REQUIRE(uv.face.size() == 12);
  REQUIRE(uv.uv.size() == 4);
  REQUIRE(uv.material == "red");
  REQUIRE(uv.material_library == "c.mtl");
  // The third face used negative indices -8 -7 -3 -4 = vertices 1 2 6 5 (1-based).
  REQUIRE(cube.faces[4] == Face{0, 1, 5});
  REQUIRE(cube.faces[5] == Face{0, 5, 4});

  // ASCII PLY with extra properties and an extra element, and the same tetrahedron in big-endian binary.
  const std::string ply_ascii =
      "ply\nformat ascii 1.0\ncomment test\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nelement face 4\nproperty list uchar int vertex_indices\n"
      "property int flags\nelement edge 1\nproperty int a\nproperty int b\nend_header\n"
      "0 0 0 255\n1 0 0 0\n0 1 0 0\n0 0 1 0\n3 0 2 1 7\n3 0 1 3 7\n3 0 3 2 7\n3 1 2 3 7\n0 1\n";
  const SurfaceMesh tet_ascii = read_mesh(write_bytes(dir / "tet.ply", ply_ascii));
  std::string ply_big =
      "ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
      "property double z\nelement face 4\nproperty list int ushort vertex_index\nend_header\n";
  const double xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int tris[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (const auto& v : xyz) {
    for (double c : v) put(ply_big, c, true);
  }
  for (const auto& t : tris) {
    put(ply_big, std::int32_t(3), true);
    for (int i : t) put(ply_big, std::uint16_t(i), true);
  }
  const SurfaceMesh tet_big = read_mesh(write_bytes(dir / "tet_big.ply", ply_big));
  const SurfaceMesh tet_off = read_mesh(write_bytes(dir / "tet.off", tetra_off));
  // OFF variants: counts on the header line, no header at all, colour header with extra values per line.
  const std::string body = std::string(tetra_off).substr(std::string(tetra_off).find('\n', 4) + 1);
  require_same(read_mesh(write_bytes(dir / "same_line.off", "OFF 4 4 0\n" + body)), tet_off, 0.0);
  require_same(read_mesh(write_bytes(dir / "headerless.off", "# comment\n4 4 0\n" + body)), tet_off, 0.0);
  require_same(
      read_mesh(write_bytes(dir / "coff.off",
                            "COFF\n4 4 0\n0 0 0 1 0 0 1\n1 0 0 1 0 0 1\n0 1 0 1 0 0 1\n0 0 1 1 0 0 1\n"
                            "3 0 2 1 255 0 0\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")),
      tet_off, 0.0);
  // The tightest legal OFF: every line as short as possible and no newline at the end.
  std::string tight = tetra_off;
  tight.pop_back();
  require_same(read_mesh(write_bytes(dir / "tight.off", tight)), tet_off, 0.0);
  require_same(tet_ascii, tet_off, 0.0);
  require_same(tet_big, tet_off, 0.0);
  REQUIRE(enclosed_volume(tet_off) == Approx(1.0 / 6.0));

  // ASCII STL with two solids: merged into one closed tetrahedron.
  std::string stl;
  for (int s = 0; s < 2; ++s) {
    stl += "solid part" + std::to_string(s) + "\n";
    for (int t = 2 * s; t < 2 * s + 2; ++t) {
      stl += "  facet normal 0 0 0\n    outer loop\n";
      for (int i : tris[t]) {
        stl += "      vertex " + std::to_string(xyz[i][0]) + " " + std::to_string(xyz[i][1]) + " " +
               std::to_string(xyz[i][2]) + "\n";
      }
      stl += "    endloop\n  endfacet\n";
    }
    stl += "endsolid part" + std::to_string(s) + "\n";
  }
  const SurfaceMesh tet_stl = read_mesh(write_bytes(dir / "tet.stl", stl));
  REQUIRE(tet_stl.vertices.size() == 4);
  REQUIRE(genus(tet_stl) == 0);
  REQUIRE(euler_characteristic(tet_stl) == 2);
  REQUIRE(enclosed_volume(tet_stl) == Approx(1.0 / 6.0));
  // A binary STL whose 80-byte header starts with "solid" is still read as binary.
  std::vector<std::array<Vec3, 3>> soup;
  for (const auto& t : tris) soup.push_back({Vec3(xyz[t[0]]), Vec3(xyz[t[1]]), Vec3(xyz[t[2]])});
  std::string bin = binary_stl(soup, 4);
  bin.replace(0, 5, "solid");
  REQUIRE(enclosed_volume(read_mesh(write_bytes(dir / "solid_header.stl", bin))) == Approx(1.0 / 6.0));
}

TEST_CASE("unreadable inputs: missing, folder, permissions, empty, unknown extension", "[mesh][io]") {
  const fs::path dir = test::scratch_dir("io_unreadable");
  expect_error<InputUnreadable>(dir / "missing.off", "no such file");
  fs::create_directories(dir / "folder.off");
  expect_error<InputUnreadable>(dir / "folder.off", "folder");
  const fs::path locked = write_bytes(dir / "locked.off", tetra_off);
  fs::permissions(locked, fs::perms::none);
  if (geteuid() != 0) expect_error<InputUnreadable>(locked, "cannot be opened");  // root reads anything
  // Root (as in CI containers) reads anything: a name longer than NAME_MAX fails for everyone.
  expect_error<InputUnreadable>(dir / (std::string(300, 'x') + ".off"), "cannot be accessed");
  expect_error<InvalidInput>(write_bytes(dir / "empty.obj", ""), "empty");
  expect_error<InvalidInput>(write_bytes(dir / "blank.off", "\n# nothing\n  \n"), "only blanks");
  expect_error<UsageError>(write_bytes(dir / "mesh.xyz", tetra_off), "unknown mesh format");
  expect_error<UsageError>(write_bytes(dir / "noext", tetra_off), "unknown mesh format");
  expect_error<InvalidInput>(write_bytes(dir / "nofaces.obj", "v 0 0 0\nv 1 0 0\n"), "no faces");
  ReadOptions small;
  small.max_file_bytes = 10;
  REQUIRE_THROWS_AS(read_mesh(dir / "blank.off", nullptr, small), InvalidInput);
  REQUIRE_THROWS_AS(write_mesh(dir / "out.vtk", make_sphere(1, 0)), UsageError);
}

TEST_CASE("lying headers are rejected before allocating", "[mesh][io]") {
  const fs::path dir = test::scratch_dir("io_lying");
  const double rss_before = peak_rss_mb();
  // OFF claiming a billion vertices in a file of about 100 bytes.
  std::string off =
      "OFF\n1000000000 2000000000 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  expect_error<InvalidInput>(write_bytes(dir / "huge.off", off),
                             "line 2: header declares 1000000000 vertices");
  // Counts beyond int.
  expect_error<InvalidInput>(write_bytes(dir / "beyond_int.off", "OFF\n99999999999 1 0\n"),
                             "header declares");
  // Binary STL: the triangle count against the file size.
  std::vector<std::array<Vec3, 3>> one{{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}};
  expect_error<InvalidInput>(write_bytes(dir / "huge.stl", binary_stl(one, 4000000000u)),
                             "declares 4000000000 triangles");
  // PLY: element counts against the body size, binary and ASCII.
  const std::string ply_head =
      "element vertex 1000000000\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1000000000\nproperty list uchar int vertex_indices\nend_header\n";
  expect_error<InvalidInput>(
      write_bytes(dir / "huge_bin.ply", "ply\nformat binary_little_endian 1.0\n" + ply_head + "0123456789"),
      "which need at least");
  expect_error<InvalidInput>(
      write_bytes(dir / "huge_ascii.ply", "ply\nformat ascii 1.0\n" + ply_head + "0 0 0\n"),
      "which need at least");
  // Counts at the top of long long imply more bytes than any integer type holds; the message once converted
  // them to unsigned long long, which UBSan reports as undefined (tests/input/fuzz/off/regressions/).
  expect_error<InvalidInput>(
      write_bytes(dir / "top.off", "OFF\n9223372036854775807 9223372036854775807 0\n0 0 0\n"),
      "which need at least 1.291e+20 bytes");
  // PLY items without properties hold no bytes: a header declaring 9e18 of them must not be looped over.
  std::string empty_element =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
      "element nothing 9000000000000000000\nend_header\n";
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)})
    for (int k = 0; k < 3; ++k) put(empty_element, float(p[k]));
  put(empty_element, std::uint8_t(3));
  for (std::int32_t i : {0, 1, 2}) put(empty_element, i);
  CHECK(read_mesh(write_bytes(dir / "empty_element.ply", empty_element)).faces.size() == 1);
  // A face line claiming a huge polygon.
  expect_error<InvalidInput>(
      write_bytes(dir / "huge_poly.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2000000000 0 1 2\n"),
      "more than the line holds");
  const double rss_after = peak_rss_mb();
  INFO("peak RSS before " << rss_before << " MB, after " << rss_after << " MB");
  // docs/input.md: the lying headers raise peak RSS by less than 64 MB (one billion vertices would need 24 GB).
  REQUIRE(rss_after < 1024);
  REQUIRE(rss_after - rss_before < 64);
}

TEST_CASE("non-finite coordinates are rejected with their location", "[mesh][io]") {
  const fs::path dir = test::scratch_dir("io_nonfinite");
  expect_error<InvalidInput>(write_bytes(dir / "nan.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"),
                             "line 4: vertex 1 has a coordinate 'nan' that is not a finite number");
  expect_error<InvalidInput>(write_bytes(dir / "inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n"),
                             "line 3");
  expect_error<InvalidInput>(write_bytes(dir / "big.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n"),
                             "line 2");
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 0.f, std::nanf("")}) put(ply, c);
  put(ply, std::uint8_t(3));
  for (int i : {0, 1, 2}) put(ply, std::int32_t(i));
  expect_error<InvalidInput>(write_bytes(dir / "nan.ply", ply), "vertex 2");
  std::vector<std::array<Vec3, 3>> soup{{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)},
                                        {Vec3(0, 0, 0), Vec3(HUGE_VAL, 0, 0), Vec3(0, 1, 0)}};
  expect_error<InvalidInput>(write_bytes(dir / "inf.stl", binary_stl(soup, 2)), "triangle 1");
  expect_error<InvalidInput>(
      write_bytes(dir / "nan_ascii.stl",
                  "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\n"
                  "vertex 0 1 0\nendloop\nendfacet\nendsolid x\n"),
      "line 5");
}

TEST_CASE("face indices out of range, including OBJ's 0 and relative indices", "[mesh][io]") {
  const fs::path dir = test::scratch_dir("io_indices");
  expect_error<InvalidInput>(write_bytes(dir / "range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
                             "line 6: face 0 uses vertex 3, out of range 0..2");
  expect_error<InvalidInput>(write_bytes(dir / "neg.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"),
                             "vertex -1");
  const std::string v3 = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  expect_error<InvalidInput>(write_bytes(dir / "zero.obj", v3 + "f 0 1 2\n"), "line 4: face vertex index 0");
  expect_error<InvalidInput>(write_bytes(dir / "rel.obj", v3 + "f -1 -2 -4\n"),
                             "line 4: face vertex index -4");
  expect_error<InvalidInput>(write_bytes(dir / "far.obj", v3 + "f 1 2 3\nf 1 2 9\n"),
                             "line 5: face uses vertex 9");
  expect_error<InvalidInput>(write_bytes(dir / "vt.obj", v3 + "vt 0 0\nf 1/1 2/1 3/2\n"),
                             "texture coordinate 2");
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n";
  expect_error<InvalidInput>(write_bytes(dir / "range.ply", ply), "line 13: face 0 uses vertex 5");
  // Extremes the readers once handled with undefined behaviour (UBSan, tests/input/fuzz/*/regressions/):
  // negating the smallest long long, and converting an index of 1e300 (an integer in ASCII PLY) to long long.
  expect_error<InvalidInput>(write_bytes(dir / "min.obj", v3 + "f -9223372036854775808 1 2\n"),
                             "index -9223372036854775808 reaches before the first of the 3 items");
  ply.replace(ply.find("3 0 1 5"), 7, "3 0 1 1e300");
  expect_error<InvalidInput>(write_bytes(dir / "far.ply", ply), "line 13: face 0 uses vertex 1e+300");
  // A second face element once took its index list's position from the first (fuzz_ply: read past the
  // properties of the second).
  std::string twice = ply;
  twice.replace(twice.find("end_header"), 0, "element face 0\nproperty uchar flag\n");
  expect_error<InvalidInput>(write_bytes(dir / "twice.ply", twice), "line 9: a second 'face' element");
}

TEST_CASE("truncated binary files and counts that differ from the header", "[mesh][io]") {
  const fs::path dir = test::scratch_dir("io_truncated");
  const SurfaceMesh sphere = make_sphere(1, 2);
  write_mesh(dir / "full.stl", sphere);
  write_mesh(dir / "full.ply", sphere);
  const std::string stl = test::read_file(dir / "full.stl"), ply = test::read_file(dir / "full.ply");
  expect_error<InvalidInput>(write_bytes(dir / "cut.stl", stl.substr(0, stl.size() - 20)), "(truncated)");
  expect_error<InvalidInput>(write_bytes(dir / "extra.stl", stl + "junk"), "extra data");
  expect_error<InvalidInput>(write_bytes(dir / "short.stl", stl.substr(0, 50)),
                             "shorter than its 84-byte header");
  expect_error<InvalidInput>(write_bytes(dir / "cut.ply", ply.substr(0, ply.size() - 7)),
                             "face " + std::to_string(sphere.faces.size() - 1) + " (byte");
  expect_error<InvalidInput>(write_bytes(dir / "extra.ply", ply + "garbage"), "extra data");
  expect_error<InvalidInput>(write_bytes(dir / "noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"),
                             "end_header");
  // OFF: a missing face line, a missing vertex line, an extra line.
  const std::string off = tetra_off;
  expect_error<InvalidInput>(write_bytes(dir / "missing_face.off", off.substr(0, off.rfind("3 1 2 3")) +
                                                                       "# padding for the size guard\n"),
                             "the file ends after 3 of the 4 faces declared at line 2");
  expect_error<InvalidInput>(
      write_bytes(dir / "missing_vertex.off",
                  "OFF\n4 0 0\n0 0 0\n1 0 0\n# a comment long enough to pass the size guard\n"),
      "the file ends after 2 of the 4 vertices");
  expect_error<InvalidInput>(write_bytes(dir / "extra.off", off + "3 0 1 2\n"), "line 11: extra data");
  // ASCII PLY: one vertex line short, and one line too many.
  std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  expect_error<InvalidInput>(write_bytes(dir / "short.ply", head + "0 0 0\n1 0 0\n3 0 1 2\n"),
                             "has more values");
  expect_error<InvalidInput>(write_bytes(dir / "long.ply", head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n"),
                             "line 14: extra data");
  // ASCII STL cut in the middle of a facet.
  expect_error<InvalidInput>(
      write_bytes(dir / "cut_ascii.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"),
      "inside the facet started at line 2");
}

TEST_CASE("corrupted files never crash: they throw InvalidInput or give a well-formed mesh", "[mesh][io]") {
  const fs::path dir = test::scratch_dir("io_corrupt");
  const SurfaceMesh sphere = make_sphere(1.0, 1);
  std::mt19937 rng(11);
  for (const char* name : {"s.off", "s.obj", "s.ply", "s.stl"}) {
    write_mesh(dir / name, sphere);
    std::ifstream in(dir / name, std::ios::binary);
    const std::string good((std::istreambuf_iterator<char>(in)), {});
    int rejected = 0, accepted = 0;
    for (int trial = 0; trial < 300; ++trial) {
      std::string bad = good;
      const int kind = trial % 3;
      std::uniform_int_distribution<std::size_t> pos(0, bad.size() - 1);
      if (kind == 0) {
        bad.resize(pos(rng));  // truncate
      } else if (kind == 1) {
        for (int k = 0; k < 3; ++k) bad[pos(rng)] = char(rng());  // overwrite bytes
      } else {
        const char* pieces[] = {"-", "9", "99999999", "nan", " ", "\n", "/", "#", "1e308", "0"};
        bad.insert(pos(rng), pieces[rng() % 10]);  // insert text
      }
      const fs::path path = write_bytes(dir / (std::string("bad_") + name), bad);
      try {
        const SurfaceMesh m = read_mesh(path);
        ++accepted;
        for (const Vec3& p : m.vertices) REQUIRE(p.allFinite());
        for (const Face& f : m.faces) {
          for (int v : f) REQUIRE((v >= 0 && v < int(m.vertices.size())));
        }
      } catch (const InvalidInput& e) {
        ++rejected;
        REQUIRE(std::string(e.what()).find('\n') == std::string::npos);
      }
    }
    INFO(name << ": " << rejected << " rejected, " << accepted << " accepted");
    REQUIRE(rejected > 100);
  }
}
