#include "foliate/render/detail/canvas.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "foliate/core/errors.hpp"

namespace foliate::detail {

Canvas::Canvas(int width, int height, const Rgb& background)
    : width_(width),
      height_(height),
      rgb_(static_cast<std::size_t>(width) * height * 3),
      coverage_(static_cast<std::size_t>(width) * height, 0.0f),
      dirty_x0_(std::numeric_limits<int>::max()),
      dirty_y0_(std::numeric_limits<int>::max()),
      dirty_x1_(std::numeric_limits<int>::min()),
      dirty_y1_(std::numeric_limits<int>::min()) {
  for (std::size_t i = 0; i < rgb_.size(); i += 3)
    std::copy(background.begin(), background.end(), rgb_.begin() + i);
}

Rgb Canvas::pixel(int x, int y) const {
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  return {rgb_[i], rgb_[i + 1], rgb_[i + 2]};
}

void Canvas::touch(int x0, int y0, int x1, int y1) {
  dirty_x0_ = std::min(dirty_x0_, x0);
  dirty_y0_ = std::min(dirty_y0_, y0);
  dirty_x1_ = std::max(dirty_x1_, x1);
  dirty_y1_ = std::max(dirty_y1_, y1);
}

// Coverage of a pixel by a stroke is approximated by its centre's distance d to the segment:
// clamp(w/2 + 1/2 - d, 0, 1), a one-pixel linear ramp at the stroke's edge.
void Canvas::add_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width_px) {
  const double h = 0.5 * width_px;
  const double pad = h + 1.0;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x(), b.x()) - pad)));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), b.y()) - pad)));
  const int x1 = std::min(width_, static_cast<int>(std::ceil(std::max(a.x(), b.x()) + pad)) + 1);
  const int y1 = std::min(height_, static_cast<int>(std::ceil(std::max(a.y(), b.y()) + pad)) + 1);
  if (x0 >= x1 || y0 >= y1) return;
  touch(x0, y0, x1, y1);
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const Eigen::Vector2d p(x + 0.5, y + 0.5);
      const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const double d = (p - (a + t * ab)).norm();
      const float c = static_cast<float>(std::clamp(h + 0.5 - d, 0.0, 1.0));
      float& cov = coverage_[static_cast<std::size_t>(y) * width_ + x];
      cov = std::max(cov, c);
    }
  }
}

void Canvas::add_disc(const Eigen::Vector2d& centre, double radius_px) {
  add_segment(centre, centre, 2.0 * radius_px);
}

void Canvas::finish_stroke(const Rgb& colour, const std::array<int, 4>& clip) {
  if (dirty_x0_ >= dirty_x1_) return;
  for (int y = dirty_y0_; y < dirty_y1_; ++y) {
    for (int x = dirty_x0_; x < dirty_x1_; ++x) {
      float& cov = coverage_[static_cast<std::size_t>(y) * width_ + x];
      const bool inside = x >= clip[0] && y >= clip[1] && x < clip[2] && y < clip[3];
      if (cov > 0 && inside) {
        const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
        for (int k = 0; k < 3; ++k)
          rgb_[i + k] = static_cast<std::uint8_t>(std::lround(rgb_[i + k] * (1.0f - cov) + colour[k] * cov));
      }
      cov = 0;
    }
  }
  dirty_x0_ = dirty_y0_ = std::numeric_limits<int>::max();
  dirty_x1_ = dirty_y1_ = std::numeric_limits<int>::min();
}

void Canvas::fill_rect(int x0, int y0, int x1, int y1, const Rgb& colour) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, width_);
  y1 = std::min(y1, height_);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
      std::copy(colour.begin(), colour.end(), rgb_.begin() + i);
    }
}

// libpng's simplified API reports errors through png_image::message instead of longjmp, so no
// setjmp frame crosses C++ code.
std::vector<unsigned char> Canvas::encode_png() const {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width_);
  image.height = static_cast<png_uint_32>(height_);
  image.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  const png_int_32 stride = width_ * 3;
  if (!png_image_write_to_memory(&image, nullptr, &size, 0, rgb_.data(), stride, nullptr))
    throw IoError(std::string("PNG encoding failed: ") + image.message);
  std::vector<unsigned char> bytes(size);
  if (!png_image_write_to_memory(&image, bytes.data(), &size, 0, rgb_.data(), stride, nullptr))
    throw IoError(std::string("PNG encoding failed: ") + image.message);
  bytes.resize(size);
  return bytes;
}

}  // namespace foliate::detail
