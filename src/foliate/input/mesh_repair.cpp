// The only translation unit of the input stage that includes CGAL (alpha wrap, hole filling, corefinement:
// slow to compile).
#include "foliate/input/mesh_repair.hpp"

// CGAL's checks stay on in this unit: the experimental autorefinement of CGAL 5.5 dereferences invalid
// handles on some inputs where an assertion would have failed (CGAL issues 3183 and 3216; pig.stl of CGAL's
// data crashed with SIGSEGV), and a failed check is an exception the repair takes as "this method failed".
#define CGAL_DEBUG
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/alpha_wrap_3.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iterator>
#include <optional>

#include "foliate/core/errors.hpp"
#include "foliate/input/detail/validation.hpp"
#include "foliate/mesh/cgal_bridge.hpp"
#include "foliate/mesh/detail/corefinement_interrupt.hpp"
#include "foliate/mesh/detail/polling_point_map.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/metrics/distance.hpp"

namespace foliate {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Mesh = CgalMesh;
using Point = CgalKernel::Point_3;

/// Defects of the data rather than the geometry: a repair would have to guess what was meant.
bool unrepairable(const SurfaceMesh& m) {
  if (m.faces.empty()) return true;
  for (const Vec3& p : m.vertices) {
    if (!p.allFinite()) return true;
  }
  for (const Face& f : m.faces) {
    for (int v : f) {
      if (v < 0 || v >= int(m.vertices.size())) return true;
    }
  }
  return false;
}

std::vector<Point> points_of(const SurfaceMesh& m) {
  std::vector<Point> p;
  p.reserve(m.vertices.size());
  for (const Vec3& v : m.vertices) p.emplace_back(v.x(), v.y(), v.z());
  return p;
}

double signed_volume(const Mesh& m, Mesh::Face_index f) {
  const auto h = m.halfedge(f);
  const auto a = m.point(m.source(h)) - CGAL::ORIGIN;
  const auto b = m.point(m.target(h)) - CGAL::ORIGIN;
  const auto c = m.point(m.target(m.next(h))) - CGAL::ORIGIN;
  return CGAL::scalar_product(a, CGAL::cross_product(b, c)) / 6;
}

double signed_volume(const Mesh& m) {
  double v = 0;
  for (const Mesh::Face_index f : m.faces()) v += signed_volume(m, f);
  return v;
}

/// Polls the interrupter inside the wrap's flood fill, every 4096 gates (well under a second).
struct WrapPoll : CGAL::Alpha_wraps_3::internal::Wrapping_default_visitor {
  Interrupter* interrupter = nullptr;
  int count = 0;
  template <typename Wrapper, typename Gate>
  void before_facet_treatment(const Wrapper&, const Gate&) {
    if ((++count & 4095) == 0) check_interrupt(*interrupter, "repair (alpha wrap)");
  }
};

/// `m`'s self-intersections replaced by the boundary of the region it encloses (CGAL 5.5's experimental
/// autorefine_and_remove_self_intersections), keeping the components that enclose a positive volume. Which
/// side of the faces CGAL keeps is not fixed (leaves/containment.cpp measured both on leaves), so both
/// orientations are tried; the closed results whose volume differs from the input's by at most
/// `max_volume_change` (relative) come, nearest first. Whether they are free of
/// self-intersections is for validation to judge: the rounded intersection points leave slivers (two
/// overlapping boxes: 4 exactly degenerate faces of 270) that its needle collapses remove.
std::vector<Mesh> autorefined(const Mesh& m, double max_volume_change, Interrupter& interrupter) {
  const double volume = signed_volume(m);
  std::vector<std::pair<double, Mesh>> results;
  for (const bool reversed : {false, true}) {
    Mesh r = m;
    if (reversed) PMP::reverse_face_orientations(r);
    const detail::InterruptingVisitor<Mesh> poll(interrupter, "repair (autorefinement)");
    try {
      if (!PMP::experimental::autorefine_and_remove_self_intersections(r, PMP::parameters::visitor(poll))) continue;
    } catch (const Interrupted&) {
      throw;
    } catch (const std::exception&) {
      continue;  // CGAL's preconditions on degenerate input
    }
    if (reversed) PMP::reverse_face_orientations(r);
    auto component = r.add_property_map<Mesh::Face_index, std::size_t>("f:component").first;
    const std::size_t count = PMP::connected_components(r, component);
    std::vector<double> part(count, 0.0);
    for (const Mesh::Face_index f : r.faces()) part[component[f]] += signed_volume(r, f);
    std::vector<std::size_t> keep;
    for (std::size_t i = 0; i < count; ++i) {
      if (part[i] > 0) keep.push_back(i);
    }
    PMP::keep_connected_components(r, keep, component);
    r.remove_property_map(component);
    r.collect_garbage();
    if (r.is_empty() || !CGAL::is_closed(r)) continue;
    // Where two crossing sheets touch, the boundary pinches at a vertex: one copy per umbrella.
    PMP::duplicate_non_manifold_vertices(r);
    const double error = std::abs(signed_volume(r) - volume);
    if (error <= max_volume_change * std::abs(volume)) results.emplace_back(error, std::move(r));
  }
  std::sort(results.begin(), results.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Mesh> out;
  for (auto& [error, r] : results) out.push_back(std::move(r));
  return out;
}

struct Candidate {
  std::optional<SurfaceMesh> mesh;
  std::optional<ValidationReport> report;
  std::string failure;  ///< why there is no valid mesh
};

/// Validates a repaired mesh; its failure names the defect left.
Candidate judge(SurfaceMesh mesh, const ValidationOptions& validation) {
  Candidate c;
  try {
    c.report = validate(mesh, validation);
    c.mesh = std::move(mesh);
  } catch (const InvalidInput& e) {
    c.failure = std::string("the result is still invalid (") + e.what() + ")";
  }
  return c;
}

/// Keeps the largest-volume component of `m` when validation wants one solid, and validates the result.
Candidate keep_largest_and_judge(Mesh m, const ValidationOptions& validation, RepairSummary& s) {
  auto component = m.add_property_map<Mesh::Face_index, std::size_t>("f:component").first;
  const std::size_t count = PMP::connected_components(m, component);
  s.components_before = int(count);
  if (count > 1 && !validation.allow_multiple_components) {
    std::vector<double> part(count, 0.0);
    for (const Mesh::Face_index f : m.faces()) part[component[f]] += signed_volume(m, f);
    std::size_t largest = 0;
    for (std::size_t i = 1; i < count; ++i) {
      if (std::abs(part[i]) > std::abs(part[largest])) largest = i;
    }
    PMP::keep_connected_components(m, std::vector<std::size_t>{largest}, component);
    m.collect_garbage();
    s.components_dropped = int(count) - 1;
    s.method.push_back("largest_component");
  }
  m.remove_property_map(component);
  return judge(from_cgal_mesh(m, "repair"), validation);
}

/// Fills the holes, autorefines the self-intersections and keeps the largest-volume component, each only
/// where needed; the rest of the surface keeps its vertices and faces. `filled` gets the mesh once every hole
/// is filled, for the wrap when a later step fails.
Candidate local_repair(const SurfaceMesh& input, const ValidationOptions& validation, const RepairOptions& options,
                       Interrupter& interrupter, RepairSummary& s, std::optional<SurfaceMesh>& filled) {
  std::vector<Point> points = points_of(input);
  std::vector<std::vector<std::size_t>> polygons;
  polygons.reserve(input.faces.size());
  for (const Face& f : input.faces) polygons.push_back({std::size_t(f[0]), std::size_t(f[1]), std::size_t(f[2])});
  // Merges coincident points, drops degenerate and repeated faces; the orientation then splits non-manifold
  // edges and vertices into boundary, so that the soup becomes a halfedge mesh.
  PMP::repair_polygon_soup(points, polygons);
  PMP::orient_polygon_soup(points, polygons);
  Mesh m;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, m);
  check_interrupt(interrupter, "repair");

  std::vector<Mesh::Halfedge_index> holes;
  PMP::extract_boundary_cycles(m, std::back_inserter(holes));
  long largest_hole = 0;
  for (const Mesh::Halfedge_index h : holes) {
    const long edges = long(CGAL::halfedges_around_face(h, m).size());
    s.boundary_edges_before += edges;
    largest_hole = std::max(largest_hole, edges);
  }
  if (largest_hole > options.max_hole_edges) {
    Candidate c;
    c.failure = "a hole has " + std::to_string(largest_hole) + " boundary edges (more than " +
                std::to_string(options.max_hole_edges) + ")";
    return c;
  }
  for (const Mesh::Halfedge_index h : holes) {
    check_interrupt(interrupter, "repair (hole filling)");
    std::vector<Mesh::Face_index> faces;
    std::vector<Mesh::Vertex_index> vertices;
    // Fairing may fail on a hole whose ring is nearly flat or tangled; the refined triangulation stays.
    PMP::triangulate_refine_and_fair_hole(m, h, std::back_inserter(faces), std::back_inserter(vertices));
    ++s.holes_filled;
  }
  if (signed_volume(m) < 0) PMP::reverse_face_orientations(m);
  if (s.holes_filled > 0) {
    s.method.push_back("fill_holes");
    filled = from_cgal_mesh(m, "repair");
  }
  check_interrupt(interrupter, "repair");

  // A flat input (a quad, a sheet) closes into two coincident layers: nothing to foliate, and CGAL 5.5's
  // autorefinement crashes on them (in.off and quad.off of CGAL's data). Validation's own bound.
  const double diagonal = bounding_box(input).diagonal();
  if (!(std::abs(signed_volume(m)) > validation.degenerate_area_ratio * std::pow(diagonal, 3))) {
    Candidate c;
    c.failure = "the closed surface encloses no volume";
    return c;
  }
  std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
  detail::PointReadPoll poll{&interrupter, "repair (self-intersection test)"};
  PMP::self_intersections(m, std::back_inserter(pairs),
                          PMP::parameters::vertex_point_map(detail::PollingPointMap(m, poll)));
  s.intersecting_pairs_before = long(pairs.size());
  if (pairs.empty()) return keep_largest_and_judge(std::move(m), validation, s);
  std::vector<Mesh> refined = autorefined(m, options.max_autorefine_volume_change, interrupter);
  s.method.push_back("autorefine");
  Candidate c;
  c.failure = "the autorefinement of " + std::to_string(pairs.size()) +
              " intersecting face pairs failed, left the mesh open or changed its volume by more than " +
              detail::num_str(100 * options.max_autorefine_volume_change) + " %";
  std::string failures;
  for (Mesh& r : refined) {
    RepairSummary tried = s;
    c = keep_largest_and_judge(std::move(r), validation, tried);
    if (c.mesh) {
      s = tried;
      return c;
    }
    failures += (failures.empty() ? "" : "; ") + c.failure;
  }
  if (!failures.empty()) c.failure = "after the autorefinement: " + failures;
  return c;
}

/// The wrap of `surface`'s triangles (as a soup: the wrap needs no connectivity) with its largest-volume
/// component kept; `surface` is the input, or the input with its holes filled (`filled`), so that the wrap
/// does not enter the solid through them. Its thickness is judged against the input's area.
Candidate wrap(const SurfaceMesh& input, const SurfaceMesh& surface, bool filled, const ValidationOptions& validation,
               const RepairOptions& options, Interrupter& interrupter, RepairSummary& s) {
  const double diagonal = bounding_box(input).diagonal();
  s.alpha = options.wrap_alpha * diagonal;
  s.offset = options.wrap_offset * diagonal;
  const std::vector<Point> points = points_of(surface);
  std::vector<std::array<std::size_t, 3>> triangles;
  triangles.reserve(surface.faces.size());
  for (const Face& f : surface.faces) triangles.push_back({std::size_t(f[0]), std::size_t(f[1]), std::size_t(f[2])});
  Mesh w;
  WrapPoll poll;
  poll.interrupter = &interrupter;
  CGAL::alpha_wrap_3(points, triangles, s.alpha, s.offset, w, CGAL::parameters::default_values(),
                     CGAL::parameters::visitor(poll));
  s.method = filled ? std::vector<std::string>{"fill_holes", "alpha_wrap"} : std::vector<std::string>{"alpha_wrap"};
  if (!filled) s.holes_filled = 0;  // the local attempt's, not used
  s.components_before = 0;
  s.components_dropped = 0;
  Candidate c;
  if (w.is_empty()) {
    c.failure = "the wrap is empty";
    return c;
  }
  const double volume = std::abs(signed_volume(w)), area = surface_area(input);
  if (volume < options.min_wrap_thickness * s.offset * area) {
    c.failure = "the wrap encloses " + detail::num_str(volume) + ", under " +
                detail::num_str(options.min_wrap_thickness) + " offsets times the input's area (" +
                detail::num_str(options.min_wrap_thickness * s.offset * area) +
                "): a thin shell around a surface that bounds no solid";
    return c;
  }
  return keep_largest_and_judge(std::move(w), validation, s);
}

std::string join(const std::vector<std::string>& parts, const char* separator) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : separator) + p;
  return out;
}

}  // namespace

ValidationReport validate_or_repair(SurfaceMesh& mesh, const ValidationOptions& validation,
                                    const RepairOptions& options, Interrupter& interrupter) {
  const SurfaceMesh input = mesh;  // validation repairs in place before it rejects
  std::string defect;
  ValidationOptions polled = validation;
  polled.interrupter = &interrupter;
  try {
    return validate(mesh, polled);
  } catch (const InvalidInput& e) {
    if (unrepairable(input)) throw;
    if (!options.enabled) {
      throw InvalidInput(std::string(e.what()) + " (--repair, Python repair=True, can make it valid: docs/input.md)");
    }
    defect = e.what();
  }
  const auto begin = std::chrono::steady_clock::now();
  RepairSummary s;
  s.defect = defect;
  s.vertices_before = int(input.vertices.size());
  s.faces_before = int(input.faces.size());
  s.volume_before = std::abs(enclosed_volume(input));

  std::optional<SurfaceMesh> filled;
  Candidate c = local_repair(input, polled, options, interrupter, s, filled);
  if (!c.mesh) {
    s.local_failure = c.failure;
    c = wrap(input, filled ? *filled : input, bool(filled), polled, options, interrupter, s);
    if (!c.mesh) {
      throw InvalidInput(defect + "; --repair did not make it valid: local repairs: " + s.local_failure +
                         "; alpha wrap: " + c.failure);
    }
  }
  mesh = std::move(*c.mesh);
  ValidationReport report = std::move(*c.report);
  const double diagonal = bounding_box(input).diagonal();
  s.hausdorff = surface_distance(mesh, input).hausdorff / diagonal;
  s.vertices_after = report.vertices;
  s.faces_after = report.faces;
  s.volume_after = report.volume;
  const std::string method = join(s.method, ", ");
  report.repairs.insert(report.repairs.begin(),
                        "--repair (" + method + "): " + std::to_string(s.faces_before) + " faces became " +
                            std::to_string(s.faces_after) + ", Hausdorff distance " + detail::num_str(s.hausdorff) +
                            " of the bounding-box diagonal");
  report.warnings.insert(report.warnings.begin(),
                         "the input was invalid (" + defect + ") and is foliated as repaired by " + method +
                             ", which departs from it by up to " + detail::num_str(s.hausdorff) +
                             " of the bounding-box diagonal (Hausdorff)");
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  report.repair = std::move(s);
  return report;
}

}  // namespace foliate
