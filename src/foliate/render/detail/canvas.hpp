#pragma once
// An 8-bit RGB raster with anti-aliased thick segments, filled rectangles and 5x7 bitmap text; encoded
// to PNG with libpng's simplified API. Internal to foliate::render.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace foliate::detail {

using Rgb = std::array<std::uint8_t, 3>;

class Canvas {
 public:
  Canvas(int width, int height, const Rgb& background);

  int width() const { return width_; }
  int height() const { return height_; }
  Rgb pixel(int x, int y) const;

  /// Adds the segments of one curve to the pending stroke; `finish_stroke` composites it once with
  /// `colour`, so joints where segments overlap are not darkened twice. Pixels outside `clip`
  /// (x0, y0, x1, y1, exclusive) are left alone.
  void add_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width_px);
  void add_disc(const Eigen::Vector2d& centre, double radius_px);
  void finish_stroke(const Rgb& colour, const std::array<int, 4>& clip);

  void fill_rect(int x0, int y0, int x1, int y1, const Rgb& colour);
  /// Upper-case 5x7 text with its top-left corner at (x, y); each font dot is `scale` pixels.
  void draw_text(int x, int y, const std::string& text, int scale, const Rgb& colour);

  /// PNG file bytes (8-bit RGB). Throws IoError when libpng fails.
  std::vector<unsigned char> encode_png() const;

 private:
  void touch(int x0, int y0, int x1, int y1);

  int width_;
  int height_;
  std::vector<std::uint8_t> rgb_;
  std::vector<float> coverage_;                    // pending stroke, 0..1 per pixel
  int dirty_x0_, dirty_y0_, dirty_x1_, dirty_y1_;  // bounding box of the pending stroke
};

/// Width in pixels of `text` drawn by Canvas::draw_text at `scale`.
int text_width(const std::string& text, int scale);
/// Height in pixels of a line of text at `scale`.
inline int text_height(int scale) { return 7 * scale; }

/// The 5x7 glyph of `c` (upper-cased; '?' for characters the font lacks): 7 rows, bit 4 = leftmost dot.
const std::array<std::uint8_t, 7>& glyph(char c);

}  // namespace foliate::detail
