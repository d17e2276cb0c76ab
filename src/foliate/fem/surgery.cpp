// Section 2.9's surgery: the t1/t2 rule, degenerate faces by area or by CGAL's shape diameter function, and
// removal with hole filling (CGAL Polygon_mesh_processing). The only translation unit with the SDF and the
// hole filling.
#include "foliate/fem/surgery.hpp"

#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh_segmentation/internal/SDF_calculation.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <iterator>
#include <numeric>
#include <unordered_map>

#include "foliate/core/errors.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/mesh/cgal_bridge.hpp"
#include "foliate/mesh/measures.hpp"

namespace foliate {
namespace {

using Kernel = CgalKernel;
using Mesh = CgalMesh;
namespace PMP = CGAL::Polygon_mesh_processing;

double face_area(const SurfaceMesh& m, const Face& f) {
  return 0.5 * (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]).norm();
}

/// The faces whose area on the leaf (the free surface inverted back to normalized coordinates) is below theta
/// times the leaf's total area.
std::vector<int> small_faces(const SurfaceMesh& surface, double theta) {
  // Not in inverted coordinates: there the inversion scales a face's area by 1/|x|^4 of its normalized position,
  // so the faces far from the source are the smallest by orders of magnitude (torus, step 0: 374 of 1536 faces
  // below 1e-5 of the total, a ring whose removal would lower the genus before the flow has done anything).
  const SurfaceMesh leaf = invert_mesh(surface);
  std::vector<double> area(leaf.faces.size());
  for (std::size_t i = 0; i < area.size(); ++i) area[i] = face_area(leaf, leaf.faces[i]);
  const double bound = theta * std::accumulate(area.begin(), area.end(), 0.0);
  std::vector<int> out;
  for (std::size_t i = 0; i < area.size(); ++i) {
    if (area[i] < bound) out.push_back(int(i));
  }
  return out;
}

/// A CGAL mesh of `faces` (a subset of m.faces, or all); returns false when a face cannot be added (not an
/// oriented manifold).
bool build(const SurfaceMesh& m, const std::vector<Face>& faces, Mesh& out) {
  try {
    out = to_cgal_mesh(m.vertices, faces, "surgery");
  } catch (const InvalidInput&) {
    return false;
  }
  return true;
}

/// The SDF criterion, or a reason why it cannot be evaluated safely (then `faces` is untouched).
std::string sdf_faces(const SurfaceMesh& surface, const SurgeryOptions& o, std::vector<int>& faces,
                      Interrupter* interrupter) {
  // The thin part before a singularity is the unflooded solid: the leaf's interior. In inverted coordinates
  // that is the unbounded complement of the domain, where rays can escape, so the SDF is taken on the leaf.
  SurfaceMesh leaf = invert_mesh(surface);
  for (const Vec3& p : leaf.vertices) {
    if (!p.allFinite()) return "a vertex of the leaf is not finite";
  }
  // CGAL shoots the rays against the face normal: the faces must be oriented outward of the leaf's solid.
  if (enclosed_volume(leaf) < 0) {
    for (Face& f : leaf.faces) std::swap(f[1], f[2]);
  }
  const double diagonal = bounding_box(leaf).diagonal();
  if (!(diagonal > 0)) return "the leaf has no extent";
  for (const Face& f : leaf.faces) {
    // A zero-area face has no normal, the precondition CGAL's SDF does not check (upstream crash reports).
    if (!(face_area(leaf, f) > 1e-14 * diagonal * diagonal)) return "the leaf has a zero-area face";
  }
  Mesh mesh;
  if (!build(leaf, leaf.faces, mesh) || !CGAL::is_closed(mesh)) return "the leaf is not a closed manifold";
  std::vector<double> sdf(leaf.faces.size(), -1.0);
  try {
    auto map = mesh.add_property_map<Mesh::Face_index, double>("f:sdf", -1.0).first;
    // CGAL::sdf_values(mesh, map, cone, rays, false) block by block of faces, so that it can be interrupted:
    // the same calculator (fast mode, rays as segments of the tree's diagonal), each face's value on its own.
    using Vpm = boost::property_map<Mesh, CGAL::vertex_point_t>::const_type;
    const CGAL::internal::SDF_calculation<Mesh, Vpm, Kernel, true> calculator(
        mesh, get(CGAL::vertex_point, mesh), false, true, Kernel());
    const std::vector<Mesh::Face_index> all(mesh.faces().begin(), mesh.faces().end());
    for (std::size_t begin = 0; begin < all.size(); begin += 256) {
      if (interrupter) check_interrupt(*interrupter, "surgery (shape diameter)");
      const std::size_t end = std::min(all.size(), begin + 256);
      calculator.calculate_sdf_values(all.begin() + begin, all.begin() + end, o.sdf_cone_angle,
                                      std::size_t(o.sdf_rays), map);
    }
    for (const auto f : mesh.faces()) sdf[f.idx()] = map[f];
  } catch (const Interrupted&) {
    throw;
  } catch (const std::exception& e) {
    return std::string("CGAL's SDF failed: ") + e.what();
  }
  for (double v : sdf) {
    if (!std::isfinite(v)) return "CGAL's SDF returned a non-finite value";
  }
  // Raw values (no CGAL post-processing, which normalizes to [0, 1] by the current extremes and so always
  // calls the thinnest face of any shape degenerate): diameters, compared with the leaf's size. -1 marks a face
  // none of whose rays hit the leaf (CGAL's convention): not thin.
  for (std::size_t i = 0; i < sdf.size(); ++i) {
    if (sdf[i] >= 0 && sdf[i] < o.mu * diagonal) faces.push_back(int(i));
  }
  return {};
}

/// Whether vertex v's remaining incident faces form one fan (the link is one path or one cycle).
bool single_fan(int v, const std::vector<int>& incident, const std::vector<Face>& faces,
                const std::vector<char>& removed) {
  std::unordered_map<int, int> next;  // link edge a -> b of each remaining face (v, a, b), counter-clockwise
  std::unordered_map<int, int> has_predecessor;
  for (int fi : incident) {
    if (removed[fi]) continue;
    const Face& f = faces[fi];
    const int k = f[0] == v ? 0 : f[1] == v ? 1 : 2;
    const int a = f[(k + 1) % 3], b = f[(k + 2) % 3];
    if (next.count(a)) return false;  // two faces on the same side of an edge: not manifold
    next[a] = b;
    has_predecessor[b] = 1;
  }
  if (next.empty()) return true;
  int starts = 0;
  for (const auto& [a, b] : next) {
    if (!has_predecessor.count(a)) ++starts;
  }
  if (starts > 1) return false;
  // One start (a path) or none: then the walk from any vertex must cover the whole link.
  int a = next.begin()->first;
  if (starts == 1) {
    for (const auto& [x, y] : next) {
      if (!has_predecessor.count(x)) a = x;
    }
  }
  std::size_t walked = 0;
  const int first = a;
  while (next.count(a) && walked <= next.size()) {
    a = next[a];
    ++walked;
    if (a == first) break;
  }
  return walked == next.size();
}

/// Edge-connected components of the remaining faces: component id per face (-1 for removed faces).
std::vector<int> face_components(const std::vector<Face>& faces, const std::vector<char>& removed, int& count) {
  std::unordered_map<std::uint64_t, std::vector<int>> by_edge;
  auto key = [](int a, int b) { return (std::uint64_t(std::min(a, b)) << 32) | std::uint32_t(std::max(a, b)); };
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (removed[i]) continue;
    for (int k = 0; k < 3; ++k) by_edge[key(faces[i][k], faces[i][(k + 1) % 3])].push_back(int(i));
  }
  std::vector<int> comp(faces.size(), -1);
  count = 0;
  for (std::size_t s = 0; s < faces.size(); ++s) {
    if (removed[s] || comp[s] >= 0) continue;
    std::vector<int> stack{int(s)};
    comp[s] = count;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        for (int g : by_edge[key(faces[f][k], faces[f][(k + 1) % 3])]) {
          if (comp[g] < 0) {
            comp[g] = count;
            stack.push_back(g);
          }
        }
      }
    }
    ++count;
  }
  return comp;
}

}  // namespace

std::string to_string(SurgeryCriterion c) {
  switch (c) {
    case SurgeryCriterion::Off: return "off";
    case SurgeryCriterion::Area: return "area";
    case SurgeryCriterion::Sdf: return "sdf";
  }
  return "off";
}

SurgeryRule::SurgeryRule(int t1, int t2) : t1_(t1), t2_(t2) {
  if (t1 < 0 || t2 <= t1) throw UsageError("surgery: the thresholds need 0 <= t1 < t2");
}

bool SurgeryRule::remove(int d) {
  const int previous = previous_;
  previous_ = d;
  if (d <= t1_) return false;
  // Section 2.9: d > t2, or d > t1 and unchanged since the previous iteration (the count stopped growing).
  return d > t2_ || d == previous;
}

DegenerateFaces find_degenerate_faces(const SurfaceMesh& surface, const SurgeryOptions& options,
                                      Interrupter* interrupter) {
  if (options.criterion == SurgeryCriterion::Off) throw UsageError("surgery: no criterion selected");
  DegenerateFaces out;
  if (options.criterion == SurgeryCriterion::Sdf) {
    out.warning = sdf_faces(surface, options, out.faces, interrupter);
    if (out.warning.empty()) {
      out.criterion = SurgeryCriterion::Sdf;
      return out;
    }
    out.warning = "surgery: the SDF criterion fell back to the area criterion (" + out.warning + ")";
    out.faces.clear();
  }
  out.criterion = SurgeryCriterion::Area;
  out.faces = small_faces(surface, options.theta);
  return out;
}

SurgeryResult remove_and_fill(const SurfaceMesh& surface, const std::vector<int>& faces) {
  SurgeryResult r;
  r.genus_before = genus(surface);
  const std::size_t nf = surface.faces.size();
  std::vector<char> removed(nf, 0);
  for (int f : faces) {
    if (f < 0 || std::size_t(f) >= nf) throw UsageError("surgery: a face index is out of range");
    removed[f] = 1;
  }
  std::vector<std::vector<int>> incident(surface.vertices.size());
  for (std::size_t i = 0; i < nf; ++i) {
    for (int k = 0; k < 3; ++k) incident[surface.faces[i][k]].push_back(int(i));
  }
  // Grow the removed set until every vertex keeps a single fan (else the rest is not a manifold with boundary
  // and an opening would touch itself at a vertex) and the rest is one edge-connected piece.
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t v = 0; v < incident.size(); ++v) {
      if (single_fan(int(v), incident[v], surface.faces, removed)) continue;
      for (int f : incident[v]) {
        if (!removed[f]) removed[f] = 1, changed = true;
      }
    }
    int count = 0;
    const std::vector<int> comp = face_components(surface.faces, removed, count);
    if (count > 1) {
      std::vector<int> size(count, 0);
      for (int c : comp) {
        if (c >= 0) ++size[c];
      }
      const int keep = int(std::max_element(size.begin(), size.end()) - size.begin());
      for (std::size_t i = 0; i < nf; ++i) {
        if (comp[i] >= 0 && comp[i] != keep) removed[i] = 1, changed = true, ++r.faces_cut_off;
      }
    }
  }
  std::vector<Face> rest;
  for (std::size_t i = 0; i < nf; ++i) {
    if (!removed[i]) rest.push_back(surface.faces[i]);
  }
  r.faces_removed = int(nf - rest.size());
  if (rest.empty()) {
    r.genus_after = r.genus_before;  // nothing left to fill: no surface, not a surgery
    return r;
  }
  Mesh mesh;
  if (!build(surface, rest, mesh)) throw SolverError("surgery: the faces left after removal are not a manifold");
  PMP::remove_isolated_vertices(mesh);
  std::vector<Mesh::Halfedge_index> borders;
  PMP::extract_boundary_cycles(mesh, std::back_inserter(borders));
  r.holes = int(borders.size());
  // Filling an opening with a disc adds 1 to the Euler characteristic; one component (ensured above).
  const int chi = int(mesh.number_of_vertices()) - int(mesh.number_of_edges()) + int(mesh.number_of_faces());
  r.genus_after = (2 - (chi + r.holes)) / 2;
  if (r.holes == 0 || r.genus_after >= r.genus_before) return r;

  for (const Mesh::Halfedge_index h : borders) {
    std::vector<Mesh::Face_index> new_faces;
    std::vector<Mesh::Vertex_index> new_vertices;
    // Refinement gives the patch the density of its rim; fairing bends it smoothly into the surface. Fairing
    // may fail on a hard rim (its bool), which leaves a valid refined patch.
    PMP::triangulate_refine_and_fair_hole(mesh, h, std::back_inserter(new_faces), std::back_inserter(new_vertices));
    if (new_faces.empty()) throw SolverError("surgery: an opening could not be triangulated");
  }
  if (!CGAL::is_closed(mesh)) throw SolverError("surgery: the surface is not closed after hole filling");
  mesh.collect_garbage();
  SurfaceMesh out = from_cgal_mesh(mesh, "surgery: hole filling");
  if (genus(out) != r.genus_after || connected_components(out) != 1) {
    throw SolverError("surgery: the filled surface does not have the expected topology");
  }
  r.surface = std::move(out);
  r.applied = true;
  return r;
}

}  // namespace foliate
