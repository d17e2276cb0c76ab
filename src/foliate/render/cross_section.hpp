#pragma once
// Planar sections of a foliation as PNG pictures: every leaf's intersection curve with a plane, coloured
// by its leaf parameter (viridis), the input's outline in black, the injection point marked (red), and a
// colour bar. The layout functions return the world-to-pixel transform of every panel, so a picture can
// be measured (tests/render checks ring radii of concentric spheres against it).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "foliate/render/render_input.hpp"

namespace foliate {

struct CrossSectionOptions {
  int width = 1200;            ///< whole figure in pixels; at least 200 + the legend (158 at text_scale 2)
  int height = 0;              ///< image height in pixels; 0 = from the aspect ratio of the sections
  double line_width_px = 2.0;  ///< width of the leaf curves; the input outline is 2 px wider
  double margin = 0.06;        ///< empty border around the section, relative to its larger extent
  int text_scale = 2;          ///< pixel size of one dot of the 5x7 bitmap font
};

/// One panel of a figure: plane point p lands at pixel
///   (origin_pixel.x + scale * (p - origin) . u,  origin_pixel.y - scale * (p - origin) . v),
/// with x to the right, y downwards, and pixel (i, j) covering [i, i+1) x [j, j+1).
struct SectionFrame {
  Plane plane;
  Vec3 origin = Vec3::Zero();  ///< projection of the injection point onto the plane
  Vec3 u = Vec3::UnitX();      ///< in-plane unit axis drawn to the right
  Vec3 v = Vec3::UnitY();      ///< in-plane unit axis drawn upwards
  double scale = 1.0;          ///< pixels per unit length
  Eigen::Vector2d origin_pixel = Eigen::Vector2d::Zero();
  std::array<int, 4> plot = {0, 0, 0, 0};  ///< plot rectangle x0, y0, x1, y1 (exclusive); curves stay inside
  std::string caption;

  Eigen::Vector2d to_pixel(const Vec3& p) const {
    const Vec3 d = p - origin;
    return {origin_pixel.x() + scale * d.dot(u), origin_pixel.y() - scale * d.dot(v)};
  }
};

/// Where everything of a figure goes: image size, panels, and the colour bar rectangle.
struct SectionLayout {
  int width = 0;
  int height = 0;
  std::vector<SectionFrame> panels;
  std::array<int, 4> colour_bar = {0, 0, 0, 0};  ///< x0, y0, x1, y1 (exclusive)
};

/// The colour of leaf parameter t in [0,1] (viridis: dark violet at 0 = outermost, yellow at 1).
std::array<std::uint8_t, 3> leaf_colour(double t);

/// The layout write_cross_section_png uses (one panel).
SectionLayout cross_section_layout(const RenderInput& in, const Plane& plane,
                                   const CrossSectionOptions& options = {});
/// The layout write_cross_section_sheet_png uses (x, y, z planes through the injection point, one scale).
SectionLayout cross_section_sheet_layout(const RenderInput& in, const CrossSectionOptions& options = {});
/// The layout write_comparison_png uses (a left, b right, one scale).
SectionLayout comparison_layout(const RenderInput& a, const RenderInput& b, const Plane& plane,
                                const CrossSectionOptions& options = {});

/// Section of every leaf with `plane`. Throws UsageError on invalid input or options, OutputError/IoError
/// when the file cannot be written (atomic write: never a partial PNG under the final name).
void write_cross_section_png(const std::filesystem::path& png, const RenderInput& in, const Plane& plane,
                             const CrossSectionOptions& options = {});

/// Three panels: the x, y and z planes through the injection point.
void write_cross_section_sheet_png(const std::filesystem::path& png, const RenderInput& in,
                                   const CrossSectionOptions& options = {});

/// Sections of two foliations of the same input side by side, at one scale, each panel labelled.
void write_comparison_png(const std::filesystem::path& png, const RenderInput& a, const std::string& label_a,
                          const RenderInput& b, const std::string& label_b, const Plane& plane,
                          const CrossSectionOptions& options = {});

}  // namespace foliate
