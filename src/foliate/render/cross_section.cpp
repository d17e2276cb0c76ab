#include "foliate/render/cross_section.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/render/detail/canvas.hpp"

namespace foliate {
namespace {

using detail::Canvas;
using detail::Rgb;
using Vec2 = Eigen::Vector2d;

const Rgb kWhite = {255, 255, 255};
const Rgb kBlack = {0, 0, 0};
const Rgb kFrame = {190, 190, 190};
const Rgb kMarker = {215, 25, 28};  // red: far from every viridis colour

struct Segment2 {
  Vec2 a, b;
};

struct Box2 {
  Vec2 min = Vec2::Constant(std::numeric_limits<double>::infinity());
  Vec2 max = Vec2::Constant(-std::numeric_limits<double>::infinity());
  bool empty() const { return !(min.x() <= max.x()); }
  void add(const Vec2& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void add(const Box2& b) {
    if (!b.empty()) add(b.min), add(b.max);
  }
};

/// Everything one panel draws, in plane coordinates ((p - origin) . u, (p - origin) . v).
struct PanelContent {
  Plane plane;
  Vec3 origin, u, v;
  std::vector<Segment2> input;
  std::vector<std::vector<Segment2>> leaves;
  std::vector<double> parameters;
  Vec2 marker;  ///< the injection point projected onto the plane
  bool marker_on_plane = true;
  Box2 extent;
  std::string caption;
};

/// Layout sizes in pixels derived from the options (text_scale sets them all).
struct Metrics {
  int ts, text_h, pad, bar_w, legend_w, key_h;
  explicit Metrics(const CrossSectionOptions& o)
      : ts(o.text_scale), text_h(detail::text_height(ts)), pad(4 * ts), bar_w(10 * ts) {
    const int labels = std::max(detail::text_width("1 INNER", ts), detail::text_width("0 OUTER", ts));
    const int key = bar_w + pad + detail::text_width("INJECTION", ts);
    legend_w = std::max({bar_w + pad + labels, detail::text_width("PARAMETER", ts), key}) + 3 * pad;
    key_h = 2 * (text_h + 2 * pad) + 2 * pad;  // the key under the colour bar: input, injection point
  }
};

void validate_options(const CrossSectionOptions& o) {
  if (o.text_scale < 1 || o.text_scale > 8) throw UsageError("cross section: text_scale must be in 1..8");
  if (!(o.line_width_px > 0.0 && o.line_width_px <= 50.0))
    throw UsageError("cross section: line_width_px must be in (0, 50]");
  if (!(o.margin >= 0.0 && o.margin < 1.0)) throw UsageError("cross section: margin must be in [0, 1)");
  const Metrics m(o);
  if (o.width < 200 + m.legend_w)
    throw UsageError("cross section: width must be at least " + std::to_string(200 + m.legend_w));
  if (o.height != 0 && (o.height < 100 || o.height > 20000))
    throw UsageError("cross section: height must be 0 or in 100..20000");
  if (o.width > 20000) throw UsageError("cross section: width must be at most 20000");
}

/// In-plane axes: for an axis-aligned plane the two other axes in the usual order (x: y right, z up;
/// y: x right, z up; z: x right, y up); a tilted plane takes those of its dominant normal axis,
/// projected onto the plane and orthonormalized.
void plane_axes(const Plane& plane, Vec3& u, Vec3& v) {
  int axis = 0;
  plane.normal.cwiseAbs().maxCoeff(&axis);
  const Vec3 pu = Vec3::Unit(axis == 0 ? 1 : 0);
  const Vec3 pv = Vec3::Unit(axis == 2 ? 1 : 2);
  const Vec3& n = plane.normal;
  u = (pu - pu.dot(n) * n).normalized();
  v = pv - pv.dot(n) * n;
  v = (v - v.dot(u) * u).normalized();
}

/// Intersection segments of a closed mesh with the plane. A vertex exactly on the plane counts as on the
/// positive side (simulation of simplicity), so every crossing edge is cut once, and the cut point of an
/// edge is computed from its lower-index end first, so both faces of the edge get the same point and the
/// curve is watertight.
std::vector<Segment2> section(const SurfaceMesh& mesh, const Plane& plane, const Vec3& origin, const Vec3& u,
                              const Vec3& v) {
  std::vector<double> d(mesh.vertices.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = plane.signed_distance(mesh.vertices[i]);
  auto cut = [&](int i, int j) {
    if (i > j) std::swap(i, j);
    const double t = d[i] / (d[i] - d[j]);
    const Vec3 p = mesh.vertices[i] + t * (mesh.vertices[j] - mesh.vertices[i]) - origin;
    return Vec2(p.dot(u), p.dot(v));
  };
  std::vector<Segment2> out;
  for (const Face& f : mesh.faces) {
    Vec2 pts[2];
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      const int i = f[k], j = f[(k + 1) % 3];
      if ((d[i] >= 0) != (d[j] >= 0) && n < 2) pts[n++] = cut(i, j);
    }
    if (n == 2) out.push_back({pts[0], pts[1]});
  }
  return out;
}

Box2 extent_of(const std::vector<Segment2>& segments) {
  Box2 b;
  for (const Segment2& s : segments) b.add(s.a), b.add(s.b);
  return b;
}

std::string axis_name(const Vec3& a) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(a[k]) > 1.0 - 1e-12) return std::string(a[k] < 0 ? "-" : "") + static_cast<char>('X' + k);
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.2g,%.2g,%.2g)", a.x(), a.y(), a.z());
  return buf;
}

/// The panel of `in` cut by `plane`, in the frame whose origin is `through` projected onto the plane.
PanelContent make_panel(const RenderInput& in, const Plane& plane, const Vec3& through) {
  PanelContent p;
  p.plane = plane;
  p.origin = through - plane.signed_distance(through) * plane.normal;
  plane_axes(plane, p.u, p.v);
  const Vec3 mark = in.injection_point - p.origin;
  p.marker = Vec2(mark.dot(p.u), mark.dot(p.v));
  p.input = section(in.input, plane, p.origin, p.u, p.v);
  p.extent = extent_of(p.input);
  for (const SurfaceMesh& leaf : in.leaves) {
    p.leaves.push_back(section(leaf, plane, p.origin, p.u, p.v));
    p.extent.add(extent_of(p.leaves.back()));
  }
  p.parameters = in.parameters;
  if (p.extent.empty()) {
    // The plane misses everything: frame the input's (or the leaves') shadow on the plane instead.
    for (const Vec3& q : in.input.vertices)
      p.extent.add(Vec2((q - p.origin).dot(p.u), (q - p.origin).dot(p.v)));
    for (const SurfaceMesh& leaf : in.leaves)
      for (const Vec3& q : leaf.vertices)
        p.extent.add(Vec2((q - p.origin).dot(p.u), (q - p.origin).dot(p.v)));
  }
  p.extent.add(p.marker);  // the injection point is always in view
  const double size = (p.extent.max - p.extent.min).maxCoeff();
  p.marker_on_plane = std::abs(plane.signed_distance(in.injection_point)) <= 1e-9 * std::max(size, 1e-300);
  if ((p.extent.max - p.extent.min).maxCoeff() <= 0.0) p.extent.add(Vec2(1, 1)), p.extent.add(Vec2(-1, -1));
  p.caption = describe_plane(plane) + "   " + axis_name(p.u) + " RIGHT, " + axis_name(p.v) + " UP";
  return p;
}

/// Places the panels in a row, all at one scale, with the colour bar on the right.
SectionLayout layout_panels(std::vector<PanelContent>& panels, bool has_title, const CrossSectionOptions& o) {
  validate_options(o);
  const Metrics m(o);
  const int n = static_cast<int>(panels.size());
  const int top = has_title ? m.text_h + 3 * m.pad : m.pad;
  const int caption_h = m.text_h + 2 * m.pad;
  const int bottom_h = m.text_h + 4 * m.pad;  // scale bar
  const int panel_w = (o.width - m.legend_w - m.pad) / n;
  const int plot_w = panel_w - 2 * m.pad;

  std::vector<Vec2> size(n), centre(n);
  double scale = std::numeric_limits<double>::infinity();
  double tallest = 0;
  for (int i = 0; i < n; ++i) {
    const Box2& e = panels[i].extent;
    const double border = o.margin * (e.max - e.min).maxCoeff();
    size[i] = (e.max - e.min).array() + 2 * border;
    centre[i] = 0.5 * (e.min + e.max);
    scale = std::min(scale, plot_w / size[i].x());
    tallest = std::max(tallest, size[i].y());
  }
  int plot_h = 0;
  if (o.height > 0) {
    plot_h = o.height - top - caption_h - bottom_h;
    if (plot_h < 50) throw UsageError("cross section: height too small for the text and the legend");
    scale = std::min(scale, plot_h / tallest);
  } else {
    // A very tall section would give a huge image: cap its height at twice the width.
    scale = std::min(scale, 2.0 * o.width / tallest);
    plot_h = static_cast<int>(std::ceil(tallest * scale));
  }

  SectionLayout layout;
  layout.width = o.width;
  layout.height = o.height > 0 ? o.height : top + caption_h + plot_h + bottom_h;
  for (int i = 0; i < n; ++i) {
    SectionFrame f;
    f.plane = panels[i].plane;
    f.origin = panels[i].origin;
    f.u = panels[i].u;
    f.v = panels[i].v;
    f.scale = scale;
    const int x0 = i * panel_w + m.pad, y0 = top + caption_h;
    f.plot = {x0, y0, x0 + plot_w, y0 + plot_h};
    const Vec2 mid(x0 + 0.5 * plot_w, y0 + 0.5 * plot_h);
    f.origin_pixel = Vec2(mid.x() - scale * centre[i].x(), mid.y() + scale * centre[i].y());
    f.caption = panels[i].caption;
    layout.panels.push_back(f);
  }
  const int bar_x0 = o.width - m.legend_w + m.pad;
  const int bar_y0 = top + caption_h + m.text_h + m.text_h / 2 + 2 * m.pad;
  const int bar_h =
      std::max(std::min(plot_h - m.text_h - m.text_h / 2 - 2 * m.pad - m.key_h, 400 * m.ts), 12 * m.text_h);
  layout.colour_bar = {bar_x0, bar_y0, bar_x0 + m.bar_w, bar_y0 + bar_h};
  if (o.height == 0) layout.height = std::max(layout.height, bar_y0 + bar_h + m.key_h + m.pad);
  return layout;
}

/// `text`, shortened with "..." to at most `width` pixels.
std::string fit(const std::string& text, int width, int scale) {
  if (detail::text_width(text, scale) <= width) return text;
  std::string out = text;
  while (!out.empty() && detail::text_width(out + "...", scale) > width) out.pop_back();
  return out + "...";
}

Rgb rgb(const std::array<std::uint8_t, 3>& c) { return {c[0], c[1], c[2]}; }

/// A round length (1, 2 or 5 times a power of ten) near a fifth of the plot width.
double scale_bar_length(double plot_width_units) {
  const double target = 0.2 * plot_width_units;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double k : {5.0, 2.0, 1.0})
    if (k * p <= target) return k * p;
  return p;
}

/// A red ring at the injection point's projection, with a dot in it when the point lies on the plane.
void draw_marker(Canvas& canvas, const Vec2& c, bool on_plane, const std::array<int, 4>& clip,
                 const CrossSectionOptions& o) {
  const double r = 4.0 * o.text_scale;
  const int steps = 32;
  for (int k = 0; k < steps; ++k) {
    const double a0 = 2 * M_PI * k / steps, a1 = 2 * M_PI * (k + 1) / steps;
    canvas.add_segment(c + r * Vec2(std::cos(a0), std::sin(a0)), c + r * Vec2(std::cos(a1), std::sin(a1)),
                       2.0);
  }
  if (on_plane) canvas.add_disc(c, 1.5);
  canvas.finish_stroke(kMarker, clip);
}

void draw_panel(Canvas& canvas, const PanelContent& p, const SectionFrame& f, const CrossSectionOptions& o) {
  const Metrics m(o);
  const auto [x0, y0, x1, y1] = f.plot;
  canvas.draw_text(x0, y0 - m.text_h - m.pad, fit(f.caption, x1 - x0, m.ts), m.ts, kBlack);
  canvas.fill_rect(x0 - 1, y0 - 1, x1 + 1, y0, kFrame);
  canvas.fill_rect(x0 - 1, y1, x1 + 1, y1 + 1, kFrame);
  canvas.fill_rect(x0 - 1, y0, x0, y1, kFrame);
  canvas.fill_rect(x1, y0, x1 + 1, y1, kFrame);

  auto px = [&](const Vec2& q) {
    return Vec2(f.origin_pixel.x() + f.scale * q.x(), f.origin_pixel.y() - f.scale * q.y());
  };
  // The input under the leaves, 2 px wider: where the outermost leaf is the boundary itself, the
  // black outline still shows as a rim around it.
  for (const Segment2& s : p.input) canvas.add_segment(px(s.a), px(s.b), o.line_width_px + 2.0);
  canvas.finish_stroke(kBlack, f.plot);
  for (std::size_t i = 0; i < p.leaves.size(); ++i) {
    for (const Segment2& s : p.leaves[i]) canvas.add_segment(px(s.a), px(s.b), o.line_width_px);
    canvas.finish_stroke(rgb(leaf_colour(p.parameters[i])), f.plot);
  }
  draw_marker(canvas, px(p.marker), p.marker_on_plane, f.plot, o);

  const double len = scale_bar_length((x1 - x0) / f.scale);
  const int bar_px = static_cast<int>(std::lround(len * f.scale));
  const int by = y1 + 2 * m.pad + m.text_h / 2;
  canvas.fill_rect(x0, by - m.ts / 2, x0 + bar_px, by - m.ts / 2 + m.ts, kBlack);
  canvas.fill_rect(x0, by - m.text_h / 2, x0 + m.ts, by + m.text_h / 2, kBlack);
  canvas.fill_rect(x0 + bar_px - m.ts, by - m.text_h / 2, x0 + bar_px, by + m.text_h / 2, kBlack);
  char label[32];
  std::snprintf(label, sizeof label, "%g", len);
  canvas.draw_text(x0 + bar_px + m.pad, by - m.text_h / 2, label, m.ts, kBlack);
}

void draw_legend(Canvas& canvas, const SectionLayout& layout, const std::vector<double>& parameters,
                 const CrossSectionOptions& o) {
  const Metrics m(o);
  const auto [x0, y0, x1, y1] = layout.colour_bar;
  canvas.draw_text(x0, y0 - m.text_h - m.text_h / 2 - m.pad, "PARAMETER", m.ts, kBlack);
  // 0 (outermost leaf) on top, reading downwards towards the injection point.
  for (int y = y0; y < y1; ++y)
    canvas.fill_rect(x0, y, x1, y + 1, rgb(leaf_colour((y - y0 + 0.5) / (y1 - y0))));
  for (double t : parameters) {
    const int y = y0 + static_cast<int>(std::lround(t * (y1 - y0 - 1)));
    canvas.fill_rect(x0 - 2 * m.ts, y, x0, y + 1, kBlack);
  }
  const char* labels[] = {"0 OUTER", "0.25", "0.5", "0.75", "1 INNER"};
  for (int k = 0; k <= 4; ++k) {
    const int y = y0 + static_cast<int>(std::lround(0.25 * k * (y1 - y0 - 1)));
    canvas.fill_rect(x1, y, x1 + m.ts + 1, y + 1, kBlack);
    canvas.draw_text(x1 + m.pad, y - m.text_h / 2, labels[k], m.ts, kBlack);
  }
  const std::array<int, 4> all = {0, 0, canvas.width(), canvas.height()};
  const int input_y = y1 + m.text_h + 3 * m.pad;
  canvas.add_segment(Vec2(x0, input_y + 0.5), Vec2(x1, input_y + 0.5), o.line_width_px + 2.0);
  canvas.finish_stroke(kBlack, all);
  canvas.draw_text(x1 + m.pad, input_y - m.text_h / 2, "INPUT", m.ts, kBlack);
  const int mark_y = input_y + m.text_h + 2 * m.pad;
  draw_marker(canvas, Vec2(0.5 * (x0 + x1), mark_y + 0.5), true, all, o);
  canvas.draw_text(x1 + m.pad, mark_y - m.text_h / 2, "INJECTION", m.ts, kBlack);
}

void write_figure(const std::filesystem::path& png, const std::vector<PanelContent>& panels,
                  const SectionLayout& layout, const std::string& title,
                  const std::vector<double>& legend_ticks, const CrossSectionOptions& o) {
  const Metrics m(o);
  Canvas canvas(layout.width, layout.height, kWhite);
  if (!title.empty()) {
    const std::string text = fit(title, layout.width - 2 * m.pad, m.ts);
    const int w = detail::text_width(text, m.ts);
    canvas.draw_text(std::max(m.pad, (layout.width - w) / 2), 2 * m.pad, text, m.ts, kBlack);
  }
  for (std::size_t i = 0; i < panels.size(); ++i) draw_panel(canvas, panels[i], layout.panels[i], o);
  draw_legend(canvas, layout, legend_ticks, o);
  const std::vector<unsigned char> bytes = canvas.encode_png();
  write_file_atomically(png, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  });
}

std::vector<PanelContent> sheet_panels(const RenderInput& in) {
  std::vector<PanelContent> panels;
  for (const char* axis : {"x", "y", "z"})
    panels.push_back(make_panel(in, parse_plane(axis, in.injection_point), in.injection_point));
  return panels;
}

/// Both panels in one frame (a's injection point), framing the union of both sections, so the same
/// point lands on the same place of each panel.
std::vector<PanelContent> comparison_panels(const RenderInput& a, const RenderInput& b, const Plane& plane) {
  std::vector<PanelContent> panels = {make_panel(a, plane, a.injection_point),
                                      make_panel(b, plane, a.injection_point)};
  Box2 both = panels[0].extent;
  both.add(panels[1].extent);
  panels[0].extent = panels[1].extent = both;
  return panels;
}

}  // namespace

std::array<std::uint8_t, 3> leaf_colour(double t) {
  // Polynomial fit of matplotlib's viridis (degree 6, max error below 1/255 per channel).
  static const double c[7][3] = {{0.2777273272234177, 0.005407344544966578, 0.3340998053353061},
                                 {0.1050930431085774, 1.404613529898575, 1.384590162594685},
                                 {-0.3308618287255563, 0.214847559468213, 0.09509516302823659},
                                 {-4.634230498983486, -5.799100973351585, -19.33244095627987},
                                 {6.228269936347081, 14.17993336680509, 56.69055260068105},
                                 {4.776384997670288, -13.74514537774601, -65.35303263337234},
                                 {-5.435455855934631, 4.645852612178535, 26.3124352495832}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  std::array<std::uint8_t, 3> out{};
  for (int k = 0; k < 3; ++k) {
    double x = c[6][k];
    for (int i = 5; i >= 0; --i) x = c[i][k] + t * x;
    out[k] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(x, 0.0, 1.0)));
  }
  return out;
}

SectionLayout cross_section_layout(const RenderInput& in, const Plane& plane,
                                   const CrossSectionOptions& options) {
  validate_render_input(in);
  std::vector<PanelContent> panels = {make_panel(in, plane, in.injection_point)};
  return layout_panels(panels, !in.title.empty(), options);
}

SectionLayout cross_section_sheet_layout(const RenderInput& in, const CrossSectionOptions& options) {
  validate_render_input(in);
  std::vector<PanelContent> panels = sheet_panels(in);
  return layout_panels(panels, !in.title.empty(), options);
}

SectionLayout comparison_layout(const RenderInput& a, const RenderInput& b, const Plane& plane,
                                const CrossSectionOptions& options) {
  validate_render_input(a);
  validate_render_input(b);
  std::vector<PanelContent> panels = comparison_panels(a, b, plane);
  return layout_panels(panels, !a.title.empty(), options);
}

void write_cross_section_png(const std::filesystem::path& png, const RenderInput& in, const Plane& plane,
                             const CrossSectionOptions& options) {
  validate_render_input(in);
  std::vector<PanelContent> panels = {make_panel(in, plane, in.injection_point)};
  const SectionLayout layout = layout_panels(panels, !in.title.empty(), options);
  write_figure(png, panels, layout, in.title, in.parameters, options);
}

void write_cross_section_sheet_png(const std::filesystem::path& png, const RenderInput& in,
                                   const CrossSectionOptions& options) {
  validate_render_input(in);
  std::vector<PanelContent> panels = sheet_panels(in);
  const SectionLayout layout = layout_panels(panels, !in.title.empty(), options);
  write_figure(png, panels, layout, in.title, in.parameters, options);
}

void write_comparison_png(const std::filesystem::path& png, const RenderInput& a, const std::string& label_a,
                          const RenderInput& b, const std::string& label_b, const Plane& plane,
                          const CrossSectionOptions& options) {
  validate_render_input(a);
  validate_render_input(b);
  std::vector<PanelContent> panels = comparison_panels(a, b, plane);
  SectionLayout layout = layout_panels(panels, !a.title.empty(), options);
  layout.panels[0].caption = label_a + ": " + layout.panels[0].caption;
  layout.panels[1].caption = label_b + ": " + layout.panels[1].caption;
  std::vector<double> ticks = a.parameters;
  ticks.insert(ticks.end(), b.parameters.begin(), b.parameters.end());
  write_figure(png, panels, layout, a.title, ticks, options);
}

}  // namespace foliate
