#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "foliate/core/errors.hpp"
#include "foliate/mapping/same_triangulation.hpp"
#include "foliate/input/io.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/distance.hpp"
#include "foliate/metrics/nesting.hpp"
#include "mapping_fixtures.hpp"
#include "test_support.hpp"

using namespace foliate;

TEST_CASE("same-triangulation leaves keep the input's faces, fit their leaves and stay nested", "[mapping]") {
  const SurfaceMesh input = make_default_shape(4);
  const std::vector<SurfaceMesh> leaves = test::star_leaves(input, 8, 0.15, 5);
  const SameTriangulation st = project_same_triangulation(input, leaves, Vec3::Zero());
  REQUIRE(st.leaves.size() == leaves.size());
  REQUIRE(st.leaves[0].vertices == input.vertices);
  for (size_t k = 0; k < st.leaves.size(); ++k) {
    REQUIRE(st.leaves[k].faces == input.faces);
    REQUIRE(st.fit[k].flipped == 0);
    REQUIRE(st.fit[k].degenerate == 0);
    // The projected mesh is a coarser polygon of the same surface: its distance is the chord error.
    // Analytic: the chord error of the subdivision-4 input's polygon against the fine leaves (sagitta 1.1e-3 of the
    // radius); 5e-3 / 1e-3 are slack.
    REQUIRE(st.fit[k].max_distance < 5e-3);
    REQUIRE(st.fit[k].mean_distance < 1e-3);
  }
  REQUIRE(st.nesting_violations == 0);
  REQUIRE(nesting_violations(st.leaves) == 0);
  // The last leaf is a sphere of radius 0.15: every projected vertex lies on its polygon.
  // Analytic: a projected vertex lies on the fine leaf's polygon, within its sagitta of the sphere.
  for (const Vec3& v : st.leaves.back().vertices) REQUIRE(v.norm() == Approx(0.15).epsilon(2e-3));
}

TEST_CASE("same-triangulation leaves kept from a longer sequence are the carried leaves at those indices, and the interrupter stops the carry",
          "[mapping]") {
  // `foliate run --same-triangulation` carries the vertices through every flow step and keeps the written
  // leaves: the kept leaves must be those of the full carry, measured against their own leaves.
  const SurfaceMesh input = make_default_shape(3);
  const std::vector<SurfaceMesh> leaves = test::star_leaves(input, 8, 0.15, 5);
  const SameTriangulation all = project_same_triangulation(input, leaves, Vec3::Zero());
  const std::vector<int> kept{0, 2, 3, 7};
  const SameTriangulation some = project_same_triangulation(input, leaves, Vec3::Zero(), {}, kept);
  REQUIRE(some.leaves.size() == kept.size());
  REQUIRE(some.fit.size() == kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    REQUIRE(some.leaves[i].vertices == all.leaves[kept[i]].vertices);
    REQUIRE(some.fit[i].flipped == all.fit[kept[i]].flipped);
    // Each kept leaf is measured against its own leaf (the chord error, as above), not its index's.
    REQUIRE(some.fit[i].max_distance < 5e-3);
  }
  REQUIRE(some.nesting_violations == 0);
  // The interrupter is polled before the first leaf's projection.
  struct Always : Interrupter {
    bool wasInterrupted(int) override { return true; }
  } always;
  SameTriangulationOptions stop;
  stop.interrupter = &always;
  REQUIRE_THROWS_AS(project_same_triangulation(input, leaves, Vec3::Zero(), stop, kept), Interrupted);
  for (const std::vector<int>& bad : {std::vector<int>{1, 2}, std::vector<int>{0, 3, 3}, std::vector<int>{0, 9},
                                      std::vector<int>{0, 4, 2}}) {
    REQUIRE_THROWS_AS(project_same_triangulation(input, leaves, Vec3::Zero(), {}, bad), UsageError);
  }
}

TEST_CASE("close leaves: the coarse projected meshes cross unless contained, and contained they nest", "[mapping]") {
  // Many leaves close together and a coarse input: the projected triangles are chords of fine leaves, and
  // where two leaves are closer than a chord's sag the raw projections cross although the leaves nest.
  // (Radial projection between star-shaped leaves keeps every vertex on its ray, which nests the chords
  // too; the normal rays used on real leaves slide vertices along the leaf.)
  const SurfaceMesh input = make_default_shape(2);
  const std::vector<SurfaceMesh> leaves = test::star_leaves(input, 40, 0.15, 5);
  REQUIRE(nesting_violations(leaves) == 0);
  SameTriangulationOptions raw;
  raw.projection = Projection::normal_ray;
  raw.containment_rounds = 0;
  const SameTriangulation crossing = project_same_triangulation(input, leaves, Vec3::Zero(), raw);
  INFO("raw projection: " << crossing.nesting_violations << " crossing pairs");
  REQUIRE(crossing.nesting_violations > 0);
  // The same containment on a finished sequence (as the volume map applies to its resampled leaves).
  std::vector<SurfaceMesh> sequence = crossing.leaves;
  const std::vector<LeafFit> sequence_fit = contain_sequence(sequence);
  REQUIRE(nesting_violations(sequence) == 0);
  REQUIRE(sequence.front().vertices == input.vertices);
  REQUIRE(sequence_fit.size() == sequence.size());
  REQUIRE(sequence_fit[0].contained_vertices == 0);
  std::vector<SurfaceMesh> mixed{input, make_default_shape(1)};
  REQUIRE_THROWS_AS(contain_sequence(mixed), InvalidInput);
  SameTriangulationOptions contained_options;
  contained_options.projection = Projection::normal_ray;
  const SameTriangulation st = project_same_triangulation(input, leaves, Vec3::Zero(), contained_options);
  REQUIRE(st.nesting_violations == 0);
  REQUIRE(nesting_violations(st.leaves) == 0);
  double moved = 0;
  int contained = 0;
  for (const LeafFit& f : st.fit) {
    moved = std::max(moved, f.containment_move);
    contained += f.contained_vertices;
  }
  // A contained vertex is pulled back towards its previous leaf, so it moves less than the leaves are apart.
  double gap = 0;
  for (size_t k = 0; k + 1 < leaves.size(); ++k) gap = std::max(gap, surface_distance(leaves[k], leaves[k + 1]).hausdorff);
  gap /= bounding_box(input).diagonal();
  INFO("contained " << contained << " vertices, largest move " << moved << ", largest gap between leaves " << gap);
  REQUIRE(contained > 0);
  REQUIRE(moved < gap);
  // And so it lags behind its leaf by less than that gap more than the raw chords do.
  double raw_fit = 0;
  for (const LeafFit& f : crossing.fit) raw_fit = std::max(raw_fit, f.max_distance);
  for (size_t k = 1; k < st.fit.size(); ++k) REQUIRE(st.fit[k].max_distance < raw_fit + gap);
}

TEST_CASE("radial projection between star-shaped leaves never folds; closest points do", "[mapping]") {
  // Shrinking in one jump from the bumpy input to a small sphere: the closest points of the concave regions
  // bunch up, while rays from the injection point are a bijection between star-shaped leaves.
  const SurfaceMesh input = make_default_shape(4);
  const std::vector<SurfaceMesh> leaves = test::star_leaves(input, 3, 0.15, 5);
  SameTriangulationOptions raw;
  raw.untangle_rounds = 0;
  raw.fit_samples = 0;
  raw.projection = Projection::closest_point;
  const SameTriangulation closest = project_same_triangulation(input, leaves, Vec3::Zero(), raw);
  raw.projection = Projection::radial;
  const SameTriangulation radial = project_same_triangulation(input, leaves, Vec3::Zero(), raw);
  const int closest_bad = closest.fit[1].flipped + closest.fit[1].degenerate;
  const int radial_bad = radial.fit[1].flipped + radial.fit[1].degenerate;
  // Radial projection between star-shaped leaves is a bijection: nothing folds.
  REQUIRE(radial_bad == 0);
  REQUIRE(radial.fit[1].ray_fallbacks == 0);
  INFO("closest-point flipped+degenerate: " << closest_bad);
  REQUIRE(closest_bad > 0);
}

TEST_CASE("resampling by volume fraction hits the requested fractions between nested leaves", "[mapping]") {
  const SurfaceMesh input = make_default_shape(3);
  SameTriangulationOptions o;
  o.fit_samples = 0;
  const SameTriangulation st = project_same_triangulation(input, test::star_leaves(input, 5, 0.2, 4), Vec3::Zero(), o);
  const std::vector<double> have = volume_fractions(st.leaves);
  REQUIRE(have.front() == 1.0);
  const std::vector<double> want = even_fractions(7, have.back());
  const std::vector<SurfaceMesh> r = resample_by_volume_fraction(st.leaves, want);
  const std::vector<double> got = volume_fractions(r);
  // Round-off.
  for (size_t i = 0; i < want.size(); ++i) REQUIRE(got[i] == Approx(want[i]).epsilon(1e-9));
  REQUIRE(nesting_violations(r) == 0);
  REQUIRE_THROWS_AS(resample_by_volume_fraction(st.leaves, {0.5 * have.back()}), UsageError);
}

TEST_CASE("textured same-triangulation leaves carry the input's UVs and material unchanged", "[mapping]") {
  namespace fs = std::filesystem;
  const fs::path dir = test::scratch_dir("mapping_texture");
  fs::create_directories(dir / "input");
  const SurfaceMesh input = make_default_shape(3);
  // A UV table with its own indexing and seams.
  TextureCoords uv = test::chart_atlas(input);
  uv.material_library = "shape.mtl";
  uv.material = "skin";
  { std::ofstream(dir / "input" / "shape.mtl") << "newmtl skin\nmap_Kd skin.png\n"; }
  write_mesh(dir / "input" / "shape.obj", input, &uv);

  TextureCoords read_uv;
  const SurfaceMesh read = read_mesh(dir / "input" / "shape.obj", &read_uv);
  SameTriangulationOptions o;
  o.fit_samples = 0;
  const SameTriangulation st = project_same_triangulation(read, test::star_leaves(read, 4, 0.2, 4), Vec3::Zero(), o);
  const fs::path out = dir / "out" / "leaves";
  fs::create_directories(out);
  const TextureCoords leaf_uv = texture_for_folder(read_uv, dir / "input", out);
  REQUIRE(fs::equivalent(out / leaf_uv.material_library, dir / "input" / "shape.mtl"));
  for (size_t k = 0; k < st.leaves.size(); ++k) {
    const fs::path file = out / ("leaf_" + std::to_string(k) + ".obj");
    write_mesh(file, st.leaves[k], &leaf_uv);
    TextureCoords back;
    const SurfaceMesh m = read_mesh(file, &back);
    REQUIRE(m.faces == input.faces);
    REQUIRE(back.uv == uv.uv);
    REQUIRE(back.face == uv.face);
    REQUIRE(back.material == "skin");
    REQUIRE(fs::equivalent(out / back.material_library, dir / "input" / "shape.mtl"));
  }
}


TEST_CASE("the degenerate-area and containment-depth thresholds act at their documented values", "[mapping]") {
  // docs/mapping.md: degenerate_area 1e-6 of the input's mean face area, containment_depth 1e-4 of its diagonal.
  SurfaceMesh input = make_sphere(1.0, 3);
  const double mean_area = surface_area(input) / double(input.faces.size());
  // Split face 0 at a point close to its first edge: a sliver of 1e-7 of the mean area (it counts as degenerate
  // at 1e-6 but not at 1e-8), seen again on the leaf, a copy of the input shrunk by 1 % about the origin, onto
  // which the radial projection maps each vertex v to 0.99 v (the closest point would move the sliver's apex
  // along its face by far more than the sliver's height).
  {
    const Face g = input.faces[0];
    const Vec3 a = input.vertices[g[0]], b = input.vertices[g[1]], c = input.vertices[g[2]];
    const Vec3 towards = (c - 0.5 * (a + b)).normalized();
    const double sine = towards.cross((b - a).normalized()).norm();
    const double height = 2.0 * 1e-7 * mean_area / (b - a).norm();
    const int p = int(input.vertices.size());
    input.vertices.push_back(0.5 * (a + b) + (height / sine) * towards);
    input.faces[0] = {g[0], g[1], p};
    input.faces.push_back({g[1], g[2], p});
    input.faces.push_back({g[2], g[0], p});
  }
  SurfaceMesh leaf = input;
  for (Vec3& v : leaf.vertices) v *= 0.99;
  SameTriangulationOptions o;
  o.projection = Projection::radial;
  o.untangle_rounds = 0;
  o.containment_rounds = 0;
  o.fit_samples = 0;
  CHECK(project_same_triangulation(input, {input, leaf}, Vec3::Zero(), o).fit[1].degenerate == 1);
  o.degenerate_area = 1e-8;
  CHECK(project_same_triangulation(input, {input, leaf}, Vec3::Zero(), o).fit[1].degenerate == 0);

  // One vertex of the inner leaf pokes out of the outer one; with one round it is put all the way back, at
  // containment_depth times the diagonal inside its outer position along the offset direction.
  const SurfaceMesh outer = make_sphere(1.0, 3);
  SurfaceMesh inner = outer;
  for (Vec3& v : inner.vertices) v *= 0.98;
  inner.vertices[5] = 1.05 * outer.vertices[5];
  std::vector<SurfaceMesh> seq = {outer, inner};
  SameTriangulationOptions c;
  c.containment_rounds = 1;
  const std::vector<LeafFit> fit = contain_sequence(seq, c);
  REQUIRE(fit.size() == 2);
  CHECK(fit[1].contained_vertices >= 1);
  CHECK(is_nested(seq[0], seq[1]));
  const double diag = bounding_box(outer).diagonal();
  CHECK((seq[1].vertices[5] - outer.vertices[5]).norm() == Approx(c.containment_depth * diag).epsilon(1e-9));
}
