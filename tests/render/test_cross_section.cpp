// Cross sections of concentric spheres, measured on the PNG read back: each leaf's curve must lie on a
// circle of the analytic radius, in pixels of the layout's world-to-pixel transform.
#include <png.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/render/cross_section.hpp"
#include "test_support.hpp"

using namespace foliate;

namespace {

struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  std::array<int, 3> at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

Image read_png(const std::filesystem::path& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  REQUIRE(png_image_begin_read_from_file(&image, path.c_str()) != 0);
  image.format = PNG_FORMAT_RGB;
  Image out;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.rgb.resize(PNG_IMAGE_SIZE(image));
  REQUIRE(png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr) != 0);
  return out;
}

/// Concentric spheres about `centre`, outermost first, parameters spread over [0,1].
RenderInput spheres(const std::vector<double>& radii, const Vec3& centre = Vec3::Zero()) {
  RenderInput in;
  in.input = make_sphere(radii.front(), 4, centre);
  in.injection_point = centre;
  for (std::size_t i = 0; i < radii.size(); ++i) {
    in.leaves.push_back(make_sphere(radii[i], 4, centre));
    in.parameters.push_back(radii.size() > 1 ? static_cast<double>(i) / (radii.size() - 1) : 0.0);
  }
  return in;
}

bool near_colour(const std::array<int, 3>& a, const std::array<std::uint8_t, 3>& b, int tolerance) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(a[k] - b[k]) > tolerance) return false;
  return true;
}

/// Radial distances (pixels, from the circle centre) of the pixels of `frame`'s plot drawn in `colour`
/// at full coverage.
std::vector<double> ring_pixels(const Image& img, const SectionFrame& frame, const Vec3& circle_centre,
                                const std::array<std::uint8_t, 3>& colour,
                                std::vector<double>* angles = nullptr) {
  const Eigen::Vector2d c = frame.to_pixel(circle_centre);
  std::vector<double> r;
  for (int y = frame.plot[1]; y < frame.plot[3]; ++y)
    for (int x = frame.plot[0]; x < frame.plot[2]; ++x)
      if (near_colour(img.at(x, y), colour, 6)) {
        const Eigen::Vector2d d = Eigen::Vector2d(x + 0.5, y + 0.5) - c;
        r.push_back(d.norm());
        if (angles) angles->push_back(std::atan2(d.y(), d.x()));
      }
  return r;
}

/// Each leaf's pixels lie within 2 px of its circle, the radius of the sphere's section by the plane,
/// and go all round it (every one of 64 angular sectors holds some).
void check_rings(const Image& img, const SectionFrame& frame, const RenderInput& in,
                 const std::vector<double>& radii, const Vec3& sphere_centre) {
  const double d = frame.plane.signed_distance(sphere_centre);
  const Vec3 circle_centre = sphere_centre - d * frame.plane.normal;
  for (std::size_t i = 0; i < radii.size(); ++i) {
    if (radii[i] <= std::abs(d)) continue;
    const double expected = std::sqrt(radii[i] * radii[i] - d * d) * frame.scale;
    std::vector<double> angles;
    const std::vector<double> r =
        ring_pixels(img, frame, circle_centre, leaf_colour(in.parameters[i]), &angles);
    INFO("leaf " << i << ", expected radius " << expected << " px, caption " << frame.caption);
    // Premise, not a tolerance: rings of at least 20 px, so the 2 px below is at most 10 %.
    REQUIRE(expected > 20.0);
    std::vector<int> sectors(64, 0);
    for (double a : angles) ++sectors[std::min(63, static_cast<int>((a + M_PI) / (2 * M_PI) * 64))];
    CHECK(std::count(sectors.begin(), sectors.end(), 0) == 0);
    double worst = 0, mean = 0;
    for (double x : r) {
      worst = std::max(worst, std::abs(x - expected));
      mean += x / r.size();
    }
    // Pixels: a ring is drawn anti-aliased with line_width_px; 2 px worst and 0.5 px mean are this test's own bounds.
    CHECK(worst <= 2.0);
    CHECK(std::abs(mean - expected) <= 0.5);
  }
}

}  // namespace

TEST_CASE("a z section of concentric spheres puts each ring at its radius", "[render]") {
  const std::vector<double> radii = {0.9, 0.6, 0.3};
  const RenderInput in = spheres(radii);
  const Plane plane = parse_plane("z", in.injection_point);
  CrossSectionOptions options;
  options.width = 900;
  const SectionLayout layout = cross_section_layout(in, plane, options);
  REQUIRE(layout.panels.size() == 1);
  const auto png = test::scratch_dir("render_z") / "section.png";
  write_cross_section_png(png, in, plane, options);
  const Image img = read_png(png);
  REQUIRE(img.width == layout.width);
  REQUIRE(img.height == layout.height);
  const SectionFrame& f = layout.panels[0];
  // The whole section fits: the outer ring (radius 0.9) is inside the plot rectangle.
  CHECK(f.to_pixel(Vec3(-0.9, 0, 0)).x() > f.plot[0]);
  CHECK(f.to_pixel(Vec3(0.9, 0, 0)).x() < f.plot[2]);
  CHECK(f.to_pixel(Vec3(0, 0.9, 0)).y() > f.plot[1]);
  CHECK(f.to_pixel(Vec3(0, -0.9, 0)).y() < f.plot[3]);
  check_rings(img, f, in, radii, Vec3::Zero());

  // The input outline (black) surrounds the outer leaf: its core pixels are 0.9 * scale out, give or take
  // half its width plus the anti-aliasing pixel.
  std::vector<double> black = ring_pixels(img, f, Vec3::Zero(), {0, 0, 0});
  REQUIRE(black.size() > 100);
  int on_outline = 0;
  for (double r : black) on_outline += std::abs(r - 0.9 * f.scale) <= options.line_width_px / 2 + 2.5;
  // 0.95: this test's own bound (the caption and scale bar are the rest).
  CHECK(on_outline >= 0.95 * black.size());  // the rest: the caption and scale bar stay outside the plot

  // The injection point is marked in red at its pixel.
  const Eigen::Vector2d c = f.to_pixel(Vec3::Zero());
  const auto centre_px = img.at(static_cast<int>(c.x()), static_cast<int>(c.y()));
  CHECK(centre_px[0] > 180);
  CHECK(centre_px[1] < 80);
}

TEST_CASE("a tilted plane off the centre cuts rings of radius sqrt(r^2 - d^2)", "[render]") {
  const std::vector<double> radii = {0.9, 0.6, 0.3};
  const Vec3 centre(0.2, -0.1, 0.3);
  const RenderInput in = spheres(radii, centre);
  // Normal (1,1,0)/sqrt 2, at distance 0.35 from the spheres' centre: the inner sphere is missed.
  const Vec3 n = Vec3(1, 1, 0).normalized();
  const double offset = -(n.dot(centre) + 0.35);
  const Plane plane = parse_plane("1,1,0," + std::to_string(offset * std::sqrt(2.0)), in.injection_point);
  // std::to_string writes 6 decimals: the offset is rounded by at most 5e-7.
  REQUIRE(std::abs(plane.signed_distance(centre) + 0.35) < 1e-6);
  CrossSectionOptions options;
  options.width = 800;
  options.line_width_px = 3;
  const SectionLayout layout = cross_section_layout(in, plane, options);
  const auto png = test::scratch_dir("render_tilted") / "section.png";
  write_cross_section_png(png, in, plane, options);
  const Image img = read_png(png);
  check_rings(img, layout.panels[0], in, radii, centre);
  CHECK(ring_pixels(img, layout.panels[0], centre, leaf_colour(1.0)).empty());
}

TEST_CASE("the sheet holds x, y and z sections at one scale", "[render]") {
  const std::vector<double> radii = {0.9, 0.6, 0.3};
  const RenderInput in = spheres(radii, Vec3(0.5, 0.5, 0.5));
  CrossSectionOptions options;
  options.width = 1200;
  const SectionLayout layout = cross_section_sheet_layout(in, options);
  REQUIRE(layout.panels.size() == 3);
  const auto png = test::scratch_dir("render_sheet") / "sheet.png";
  write_cross_section_sheet_png(png, in, options);
  const Image img = read_png(png);
  for (int k = 0; k < 3; ++k) {
    const SectionFrame& f = layout.panels[k];
    CHECK(std::abs(f.plane.normal[k]) == 1.0);
    CHECK(f.scale == layout.panels[0].scale);
    CHECK(f.plot[2] <= (k + 1 < 3 ? layout.panels[k + 1].plot[0] : layout.colour_bar[0]));
    check_rings(img, f, in, radii, in.injection_point);
  }
}

TEST_CASE("a comparison puts both foliations side by side in one frame", "[render]") {
  const std::vector<double> ra = {0.9, 0.6, 0.3}, rb = {0.9, 0.45};
  const RenderInput a = spheres(ra), b = spheres(rb);
  const Plane plane = parse_plane("y", Vec3::Zero());
  const SectionLayout layout = comparison_layout(a, b, plane);
  REQUIRE(layout.panels.size() == 2);
  CHECK(layout.panels[0].scale == layout.panels[1].scale);
  const auto png = test::scratch_dir("render_compare") / "compare.png";
  write_comparison_png(png, a, "fem", b, "levelset", plane);
  const Image img = read_png(png);
  check_rings(img, layout.panels[0], a, ra, Vec3::Zero());
  check_rings(img, layout.panels[1], b, rb, Vec3::Zero());
  // b's leaves have parameters 0 and 1 only: its panel has no pixel in the colour of a's middle leaf.
  CHECK(ring_pixels(img, layout.panels[1], Vec3::Zero(), leaf_colour(0.5)).empty());
}

TEST_CASE("the colour map runs from viridis violet to yellow", "[render]") {
  const auto lo = leaf_colour(0.0), mid = leaf_colour(0.5), hi = leaf_colour(1.0);
  // matplotlib's viridis: #440154 at 0, #21918c at 0.5, #fde725 at 1 (the fit is within a few units).
  CHECK(std::abs(lo[0] - 0x44) <= 8);
  CHECK(std::abs(lo[2] - 0x54) <= 8);
  CHECK(std::abs(mid[0] - 0x21) <= 8);
  CHECK(std::abs(mid[1] - 0x91) <= 8);
  CHECK(std::abs(mid[2] - 0x8c) <= 8);
  CHECK(std::abs(hi[0] - 0xfd) <= 8);
  CHECK(std::abs(hi[1] - 0xe7) <= 8);
  CHECK(std::abs(hi[2] - 0x25) <= 12);
}

TEST_CASE("cross sections refuse bad input and options and write atomically", "[render]") {
  RenderInput in = spheres({0.9, 0.3});
  const auto dir = test::scratch_dir("render_errors");
  const Plane plane = parse_plane("z", Vec3::Zero());
  in.parameters.pop_back();
  CHECK_THROWS_AS(write_cross_section_png(dir / "a.png", in, plane), UsageError);
  in.parameters = {0.0, 1.5};
  CHECK_THROWS_AS(write_cross_section_png(dir / "a.png", in, plane), UsageError);
  in.parameters = {0.0, 1.0};
  CrossSectionOptions tiny;
  tiny.width = 50;
  CHECK_THROWS_AS(write_cross_section_png(dir / "a.png", in, plane, tiny), UsageError);
  CHECK_THROWS_AS(write_cross_section_png(dir / "missing" / "a.png", in, plane), OutputError);
  CHECK(std::filesystem::is_empty(dir));
}
