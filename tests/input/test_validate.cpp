#include <catch2/catch.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "foliate/core/errors.hpp"
#include "foliate/input/io.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/input/validate.hpp"
#include "test_support.hpp"

using namespace foliate;

namespace {

SurfaceMesh combine(SurfaceMesh a, const SurfaceMesh& b) {
  const int offset = int(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (Face f : b.faces) a.faces.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  return a;
}

/// Runs validate expecting InvalidInput whose one-line message contains `fragment`.
std::string expect_invalid(SurfaceMesh mesh, const std::string& fragment,
                           const ValidationOptions& options = {}) {
  std::string message;
  try {
    validate(mesh, options);
    FAIL("validate accepted a mesh that should fail with: " << fragment);
  } catch (const InvalidInput& e) {
    message = e.what();
  }
  INFO(message);
  CHECK(message.find('\n') == std::string::npos);
  CHECK(message.find(fragment) != std::string::npos);
  return message;
}

bool has_text(const std::vector<std::string>& lines, const std::string& fragment) {
  for (const auto& l : lines) {
    if (l.find(fragment) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("clean shapes pass with the right genus and measures", "[mesh][validate]") {
  SurfaceMesh sphere = make_sphere(2.0, 4, Vec3(1, 2, 3));
  const ValidationReport r = validate(sphere);
  REQUIRE(r.repairs.empty());
  REQUIRE(r.warnings.empty());
  REQUIRE(r.genus == 0);
  REQUIRE(r.components == 1);
  REQUIRE(r.self_intersections_checked);
  REQUIRE(r.faces == int(sphere.faces.size()));
  // Analytic: the polygon's volume and area fall short of the sphere's by its chords (icosphere: 0.86 % / 0.48 % at 3
  // subdivisions, 0.22 % / 0.12 % at 4, 0.05 % / 0.03 % at 5).
  REQUIRE(r.volume == Approx(4.0 / 3.0 * M_PI * 8).epsilon(5e-3));
  REQUIRE(r.area == Approx(4 * M_PI * 4).epsilon(5e-3));
  REQUIRE(r.bbox.diagonal() == Approx(std::sqrt(3.0) * 4).epsilon(1e-3));
  SurfaceMesh torus = make_torus(1.0, 0.3, 48, 24);
  REQUIRE(validate(torus).genus == 1);
  SurfaceMesh shape = make_default_shape(4);
  REQUIRE(validate(shape).genus == 0);
}

TEST_CASE("orientation is repaired: inward and inconsistent faces", "[mesh][validate]") {
  const SurfaceMesh sphere = make_sphere(1.0, 3);
  SurfaceMesh inward = sphere;
  flip_orientation(inward);
  ValidationReport r = validate(inward);
  REQUIRE(r.faces_reoriented == int(sphere.faces.size()));
  REQUIRE(has_text(r.repairs, "faced inward"));
  REQUIRE(inward.faces == sphere.faces);

  // Flip every third face: BFS makes them agree with the majority again.
  SurfaceMesh mixed = sphere;
  int flipped = 0;
  for (std::size_t f = 0; f < mixed.faces.size(); f += 3, ++flipped)
    std::swap(mixed.faces[f][1], mixed.faces[f][2]);
  r = validate(mixed);
  REQUIRE(r.faces_reoriented == flipped);
  REQUIRE(has_text(r.repairs, "reoriented " + std::to_string(flipped) + " faces"));
  REQUIRE(mixed.faces == sphere.faces);
  REQUIRE(enclosed_volume(mixed) == Approx(enclosed_volume(sphere)));
}

TEST_CASE("unused vertices, duplicate vertices and repeated faces are repaired", "[mesh][validate]") {
  const SurfaceMesh sphere = make_sphere(1.0, 3);
  SurfaceMesh m = sphere;
  m.vertices.push_back(Vec3(5, 5, 5));
  m.vertices.insert(m.vertices.begin(), Vec3(-7, 0, 0));
  for (Face& f : m.faces) {
    for (int& v : f) ++v;
  }
  m.faces.push_back(m.faces[10]);
  ValidationReport r = validate(m);
  REQUIRE(r.unused_vertices_removed == 2);
  REQUIRE(r.duplicate_faces_removed == 1);
  REQUIRE(r.vertices == int(sphere.vertices.size()));
  REQUIRE(r.faces == int(sphere.faces.size()));
  REQUIRE(r.genus == 0);

  // A seam: the faces on one side of the equator use copies of the equator vertices. Unmerged the mesh
  // would be open; merged it is the closed sphere again.
  SurfaceMesh seam = sphere;
  std::vector<int> copy(seam.vertices.size(), -1);
  for (Face& f : seam.faces) {
    const Vec3 c = (seam.vertices[f[0]] + seam.vertices[f[1]] + seam.vertices[f[2]]) / 3.0;
    if (c.z() <= 0) continue;
    for (int& v : f) {
      if (std::abs(seam.vertices[v].z()) > 1e-12) continue;
      if (copy[v] < 0) {
        copy[v] = int(seam.vertices.size());
        seam.vertices.push_back(seam.vertices[v]);
      }
      v = copy[v];
    }
  }
  const int copies = int(seam.vertices.size() - sphere.vertices.size());
  REQUIRE(copies > 10);
  REQUIRE(euler_characteristic(seam) != 2);
  r = validate(seam);
  REQUIRE(r.duplicate_vertices_merged == copies);
  REQUIRE(has_text(r.repairs, "merged " + std::to_string(copies) + " vertices"));
  REQUIRE(r.genus == 0);
  REQUIRE(r.vertices == int(sphere.vertices.size()));
}

TEST_CASE("texture coordinates follow the faces through the repairs", "[mesh][validate]") {
  const SurfaceMesh sphere = make_sphere(1.0, 3);
  // Texture index = vertex index: after any repair each corner must still point at its vertex's uv.
  SurfaceMesh m = sphere;
  TextureCoords uv;
  for (const Vec3& p : m.vertices) uv.uv.emplace_back(p.x() + 2 * p.z(), p.y() - p.z());
  flip_orientation(m);
  for (std::size_t f = 0; f < m.faces.size(); f += 5) std::swap(m.faces[f][1], m.faces[f][2]);
  m.faces.push_back(m.faces[7]);
  m.faces.push_back({m.faces[3][0], m.faces[3][0], m.faces[3][1]});
  uv.face = m.faces;
  const ValidationReport r = validate(m, {}, &uv);
  REQUIRE(r.faces_reoriented > 0);
  REQUIRE(r.duplicate_faces_removed == 1);
  REQUIRE(r.degenerate_faces_removed == 1);
  REQUIRE(m.faces == sphere.faces);
  REQUIRE(uv.face.size() == m.faces.size());
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = m.vertices[m.faces[f][k]];
      // Round-off: the texture coordinates are carried, not recomputed.
      REQUIRE((uv.uv[uv.face[f][k]] - Eigen::Vector2d(p.x() + 2 * p.z(), p.y() - p.z())).norm() < 1e-12);
    }
  }
  uv.face.pop_back();
  REQUIRE_THROWS_AS(validate(m, {}, &uv), UsageError);
}

TEST_CASE("two solids touching at one point stay unmerged and are two components", "[mesh][validate]") {
  // Two spheres whose vertices (0,0,1) and (0,0,-1)+(0,0,2) coincide: merging would pinch them.
  const SurfaceMesh a = make_sphere(1.0, 2), b = make_sphere(1.0, 2, Vec3(0, 0, 2));
  const SurfaceMesh pair = combine(a, b);
  expect_invalid(pair, "2 connected components");
  ValidationOptions allow;
  allow.allow_multiple_components = true;
  // Touching at a point is an intersection of the two surfaces for the exact test.
  expect_invalid(pair, "self-intersecting: 36 pairs", allow);
  allow.check_self_intersections = false;
  SurfaceMesh m = pair;
  const ValidationReport r = validate(m, allow);
  REQUIRE(r.components == 2);
  REQUIRE(r.duplicate_vertices_merged == 0);
  REQUIRE(has_text(r.warnings, "left unmerged"));
  REQUIRE(r.volume == Approx(2 * enclosed_volume(a)));
}

TEST_CASE("a hollow solid: the cavity wall is oriented inward", "[mesh][validate]") {
  SurfaceMesh outer = make_sphere(2.0, 3), inner = make_sphere(1.0, 3);
  SurfaceMesh hollow = combine(outer, inner);  // both outward as built: the cavity's wall must be flipped
  ValidationOptions allow;
  allow.allow_multiple_components = true;
  const ValidationReport r = validate(hollow, allow);
  REQUIRE(r.components == 2);
  REQUIRE(r.faces_reoriented == int(inner.faces.size()));
  REQUIRE(r.volume == Approx(enclosed_volume(outer) - enclosed_volume(inner)));
}

TEST_CASE("open, non-manifold, non-orientable and flat meshes are rejected", "[mesh][validate]") {
  const SurfaceMesh sphere = make_sphere(1.0, 2);
  SurfaceMesh open = sphere;
  open.faces.pop_back();
  expect_invalid(open, "not closed: 3 boundary edges");
  open.faces.pop_back();
  expect_invalid(open, "boundary edges");

  // A fin: one extra triangle hanging on an edge makes that edge carry three faces.
  SurfaceMesh fin = sphere;
  const Face f0 = fin.faces[0];
  fin.vertices.push_back(Vec3(3, 3, 3));
  fin.faces.push_back({f0[0], f0[1], int(fin.vertices.size()) - 1});
  fin.faces.push_back({f0[1], f0[0], int(fin.vertices.size()) - 1});
  expect_invalid(fin, "non-manifold edges shared by more than two faces (e.g. 4 faces");

  // Two tetrahedra sharing one vertex (same index): a non-manifold vertex.
  SurfaceMesh bowtie;
  bowtie.vertices = {Vec3(0, 0, 0),  Vec3(1, 0, 0),  Vec3(0, 1, 0), Vec3(0, 0, 1),
                     Vec3(-1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, -1)};
  bowtie.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 4, 5}, {0, 6, 4}, {0, 5, 6}, {4, 6, 5}};
  expect_invalid(bowtie, "1 non-manifold vertices where separate fans of faces meet (e.g. vertex 0");

  // A closed surface that encloses nothing: a triangle and its reverse.
  SurfaceMesh flat;
  flat.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  flat.faces = {{0, 1, 2}, {0, 2, 1}};
  expect_invalid(flat, "encloses no volume");

  SurfaceMesh empty;
  expect_invalid(empty, "empty");
  SurfaceMesh nan = sphere;
  nan.vertices[7].x() = std::nan("");
  expect_invalid(nan, "vertex 7 has a non-finite coordinate");
  SurfaceMesh bad_index = sphere;
  bad_index.faces[3][1] = 100000;
  expect_invalid(bad_index, "face 3 uses vertex 100000");
}

TEST_CASE("a closed non-orientable surface is rejected", "[mesh][validate]") {
  // The 6-vertex triangulation of the real projective plane: closed, every edge in two faces, every
  // vertex link one cycle, but no consistent orientation exists.
  SurfaceMesh rp2;
  for (int i = 0; i < 6; ++i) rp2.vertices.push_back(Vec3(std::cos(i), std::sin(i), 0.1 * i * i));
  rp2.faces = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 1},
               {1, 2, 4}, {2, 3, 5}, {3, 4, 1}, {4, 5, 2}, {5, 1, 3}};
  REQUIRE(euler_characteristic(rp2) == 1);
  expect_invalid(rp2, "not orientable");
}

TEST_CASE("coordinates that normalization cannot keep precise are rejected", "[mesh][validate]") {
  expect_invalid(make_sphere(1e-160, 2), "outside [1e-150, 1e150]");
  expect_invalid(make_sphere(1e160, 2), "outside [1e-150, 1e150]");
  expect_invalid(make_sphere(1.0, 2, Vec3(1e13, 0, 0)), "ratio above 1e12");
  SurfaceMesh far = make_sphere(1.0, 2, Vec3(1e6, 0, 0));
  REQUIRE(validate(far).genus == 0);
}

TEST_CASE("near-zero-area needles and caps are removed safely", "[mesh][validate]") {
  const SurfaceMesh sphere = make_sphere(1.0, 3);
  // Needles: split an edge at a point 1e-14 from one end; both faces beside the short piece are needles.
  SurfaceMesh needle = sphere;
  const Face f = needle.faces[0];
  const int a = f[0], b = f[1], c = f[2];
  int g = -1, d = -1;
  for (std::size_t i = 0; i < needle.faces.size(); ++i) {
    const Face& h = needle.faces[i];
    for (int k = 0; k < 3; ++k) {
      if (h[k] == b && h[(k + 1) % 3] == a) g = int(i), d = h[(k + 2) % 3];
    }
  }
  REQUIRE(g >= 0);
  const int m = int(needle.vertices.size());
  needle.vertices.push_back(needle.vertices[a] + 1e-14 * (needle.vertices[b] - needle.vertices[a]));
  needle.faces[0] = {a, m, c};
  needle.faces.push_back({m, b, c});
  needle.faces[g] = {b, m, d};
  needle.faces.push_back({m, a, d});
  ValidationReport r = validate(needle);
  REQUIRE(r.degenerate_faces_removed == 2);
  REQUIRE(r.degenerate_faces_remaining == 0);
  REQUIRE(r.faces == int(sphere.faces.size()));
  REQUIRE(r.genus == 0);
  // Round-off: removing needles 1e-14 long changes the volume by about that.
  REQUIRE(r.volume == Approx(enclosed_volume(sphere)).epsilon(1e-12));

  // A cap: move a corner onto the midpoint of its opposite edge; flipping that edge removes it.
  SurfaceMesh cap = sphere;
  cap.vertices[c] = 0.5 * (cap.vertices[a] + cap.vertices[b]);
  TextureCoords uv;  // texture index = vertex index: the flip must keep that for every corner
  uv.face = cap.faces;
  r = validate(cap, {}, &uv);
  REQUIRE(uv.face == cap.faces);
  REQUIRE(r.degenerate_faces_removed >= 1);
  REQUIRE(r.degenerate_faces_remaining == 0);
  REQUIRE(r.genus == 0);
  REQUIRE(r.faces == int(sphere.faces.size()));
  const double min_area = 1e-12 * r.bbox.diagonal() * r.bbox.diagonal();
  for (const Face& h : cap.faces) {
    REQUIRE((cap.vertices[h[1]] - cap.vertices[h[0]]).cross(cap.vertices[h[2]] - cap.vertices[h[0]]).norm() >
            2 * min_area);
  }
}

TEST_CASE("a knife edge is a folded edge: tolerated, counted and named in a warning", "[mesh][validate]") {
  // A prism over the triangle (0, 0), (1, 0.04), (1, -0.04): its two long faces meet at x = 0 at an interior
  // angle of 4.6 degrees (normals 175 degrees apart); every other edge is at 90 degrees or flat.
  SurfaceMesh m;
  const double y[3] = {0.0, 0.04, -0.04}, x[3] = {0.0, 1.0, 1.0};
  for (double z : {0.0, 1.0})
    for (int i = 0; i < 3; ++i) m.vertices.emplace_back(x[i], y[i], z);
  m.faces = {{0, 2, 1}, {3, 4, 5}};
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    m.faces.push_back({i, j, j + 3});
    m.faces.push_back({i, j + 3, i + 3});
  }
  SurfaceMesh given = m;
  const ValidationReport r = validate(m);
  REQUIRE(r.folded_edges == 1);
  REQUIRE(has_text(r.warnings, "1 folded edges"));
  REQUIRE(has_text(r.warnings, "near (0, 0, 0.5)"));
  // Its edge vertices have no inward offset direction, but flattening them would flatten the prism: the
  // fold repair refuses (volume) and leaves the input as given.
  REQUIRE(r.fold_vertices_moved == 0);
  REQUIRE(r.fold_vertices_remaining > 0);
  REQUIRE(r.warnings.size() == 2);
  REQUIRE(has_text(r.warnings, "are left in place: flattening them would change the volume by"));
  REQUIRE_FALSE(has_text(r.repairs, "flatten"));
  REQUIRE(m.vertices == given.vertices);
  // Opened to 60 degrees the same prism has no folded edge.
  SurfaceMesh open = m;
  for (Vec3& v : open.vertices) v.y() *= 0.577 / 0.04;
  REQUIRE(validate(open).folded_edges == 0);
}

TEST_CASE("a flap folded into the solid is flattened: its vertex moves to its ring's centroid",
          "[mesh][validate]") {
  // The top vertex of a sphere pulled down under the surface and sideways past one edge of its ring: the
  // faces on that edge turn over (their normals point into the solid) and tuck a thin pocket of the outside
  // under the surface. No direction makes a positive angle with all its faces' normals, so no inward offset
  // of the mesh stays inside it there.
  SurfaceMesh m = make_sphere(1.0, 3);
  int top = 0;
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    if (m.vertices[v].z() > m.vertices[top].z()) top = int(v);
  }
  const std::vector<std::vector<int>> ring = vertex_neighbours(m);
  Vec3 centroid = Vec3::Zero();
  for (int w : ring[top]) centroid += m.vertices[w];
  centroid /= double(ring[top].size());
  const Face* edge = nullptr;
  for (const Face& f : m.faces) {
    if (std::count(f.begin(), f.end(), top)) edge = &f;
  }
  const int k = int(std::find(edge->begin(), edge->end(), top) - edge->begin());
  const Vec3 mid = 0.5 * (m.vertices[(*edge)[(k + 1) % 3]] + m.vertices[(*edge)[(k + 2) % 3]]);
  const double reach = (mid - centroid).norm();
  m.vertices[top] = centroid + 2.2 * (mid - centroid) - Vec3(0, 0, reach);
  std::vector<char> fold;
  offset_directions(m, fold);
  REQUIRE(fold[top]);

  ValidationOptions keep;
  keep.flatten_folds = false;
  SurfaceMesh given = m;
  const ValidationReport kept = validate(given, keep);
  REQUIRE(kept.fold_vertices_moved == 0);
  REQUIRE(given.vertices == m.vertices);

  const double volume = enclosed_volume(m);
  const ValidationReport r = validate(m);
  INFO((r.repairs.empty() ? std::string("no repair") : r.repairs[0]) << (r.warnings.empty() ? std::string() : "; " + r.warnings[0]));
  REQUIRE(r.fold_vertices_moved == 1);
  REQUIRE(r.fold_vertices_remaining == 0);
  REQUIRE(has_text(r.repairs, "moved 1 vertices to flatten flaps folded into the solid"));
  REQUIRE(r.warnings.empty());
  REQUIRE(r.folded_edges == 0);
  // Round-off: the flattened vertex is placed at the centroid.
  REQUIRE((m.vertices[top] - centroid).norm() < 1e-12);
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    if (int(v) != top) REQUIRE(m.vertices[v] == given.vertices[v]);
  }
  offset_directions(m, fold);
  REQUIRE(std::count(fold.begin(), fold.end(), 1) == 0);
  // Spec: docs/input.md flatten_folds_volume_change 1e-3.
  REQUIRE(std::abs(enclosed_volume(m) - volume) < 1e-3 * volume);
}

TEST_CASE("self-intersections are found, and the check can be switched off", "[mesh][validate]") {
  SurfaceMesh dented = make_sphere(1.0, 3);
  // Pull the north pole through the south pole: its fan pierces the bottom of the sphere.
  int top = 0;
  for (std::size_t v = 0; v < dented.vertices.size(); ++v) {
    if (dented.vertices[v].z() > dented.vertices[top].z()) top = int(v);
  }
  dented.vertices[top] = Vec3(0, 0, -1.5);
  expect_invalid(dented, "self-intersecting:");
  ValidationOptions off;
  off.check_self_intersections = false;
  const ValidationReport r = validate(dented, off);
  REQUIRE_FALSE(r.self_intersections_checked);
}

TEST_CASE("real meshes: clean ones pass with their genus, defective ones fail", "[mesh][validate][real]") {
  const std::pair<const char*, int> clean[] = {{"hand.off", 0},  {"dino.off", 0},    {"homer.off", 0},
                                               {"bear.off", 0},  {"knot1.off", 1},   {"eight.off", 2},
                                               {"femur.off", 2}, {"elephant.off", 3}};
  for (const auto& [name, g] : clean) {
    SurfaceMesh m = read_mesh(test::real_mesh(name));
    const auto begin = std::chrono::steady_clock::now();
    const ValidationReport r = validate(m);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    INFO(name << ": " << r.faces << " faces, validated in " << s << " s");
    REQUIRE(r.genus == g);
    REQUIRE(r.components == 1);
    REQUIRE(r.volume > 0);
    // hand.off's two edges whose faces turn back on each other, and the few flap vertices of hand.off,
    // homer.off, elephant.off and dino.off with no inward offset direction, are flattened: afterwards every
    // vertex has one, and no edge is folded.
    // femur.off's folds are refused (flattening them makes faces intersect) and stay, with warnings.
    std::vector<char> fold;
    offset_directions(m, fold);
    if (std::string(name) == "femur.off") {
      REQUIRE(r.folded_edges == 2);
      REQUIRE(r.fold_vertices_moved == 0);
      REQUIRE(r.fold_vertices_remaining == std::count(fold.begin(), fold.end(), 1));
      REQUIRE(has_text(r.warnings, "are left in place: flattening them made faces intersect"));
      REQUIRE(r.warnings.size() == 2);
      continue;
    }
    REQUIRE(r.folded_edges == 0);
    REQUIRE(r.warnings.empty());
    REQUIRE(r.fold_vertices_remaining == 0);
    REQUIRE(r.repairs.size() == (r.fold_vertices_moved > 0 ? 1u : 0u));
    REQUIRE(std::count(fold.begin(), fold.end(), 1) == 0);
  }
  expect_invalid(read_mesh(test::real_mesh("man.off")), "self-intersecting:");
  expect_invalid(read_mesh(test::real_mesh("camel.off")), "self-intersecting:");
  expect_invalid(read_mesh(test::real_mesh("mushroom.off")), "not closed:");
}

TEST_CASE("armadillo validates as a clean genus-0 solid", "[mesh][validate][real]") {
  SurfaceMesh m = read_mesh(test::real_mesh("armadillo.off"));
  const ValidationReport r = validate(m);
  INFO("topology " << r.stats.seconds.at("validate.topology") << " s, self-intersections "
                   << r.stats.seconds.at("validate.self_intersections") << " s");
  REQUIRE(r.genus == 0);
  REQUIRE(r.components == 1);
  REQUIRE(r.faces > 50000);
}
