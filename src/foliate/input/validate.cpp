#include "foliate/input/validate.hpp"

#include <algorithm>
#include <map>
#include <numeric>

#include "foliate/input/detail/validation.hpp"
#include "foliate/mesh/detail/self_intersections.hpp"

namespace foliate {

namespace detail {

namespace {

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

Topology analyze(const SurfaceMesh& mesh) {
  const int nf = int(mesh.faces.size());
  Topology t;
  std::vector<std::pair<std::uint64_t, int>> he(3 * std::size_t(nf));
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k)
      he[3 * f + k] = {edge_key(mesh.faces[f][k], mesh.faces[f][(k + 1) % 3]), 3 * f + k};
  }
  std::sort(he.begin(), he.end());
  t.opposite.assign(he.size(), -1);
  for (std::size_t i = 0; i < he.size();) {
    std::size_t j = i;
    while (j < he.size() && he[j].first == he[i].first) ++j;
    const int a = int(he[i].first >> 32), b = int(he[i].first & 0xffffffffu);
    if (j - i == 1) {
      if (t.boundary_edges++ == 0) t.boundary_example[0] = a, t.boundary_example[1] = b;
    } else if (j - i == 2) {
      t.opposite[he[i].second] = he[i + 1].second;
      t.opposite[he[i + 1].second] = he[i].second;
    } else if (t.nonmanifold_edges++ == 0) {
      t.nonmanifold_example[0] = a, t.nonmanifold_example[1] = b;
      t.nonmanifold_example_faces = int(j - i);
    }
    i = j;
  }
  // A vertex is manifold when its corners form one fan: join the corners of a vertex across every
  // two-face edge, then count the groups per vertex.
  std::vector<int> parent(he.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto corner_of = [&](int f, int v) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.faces[f][k] == v) return 3 * f + k;
    }
    return -1;
  };
  for (int h = 0; h < 3 * nf; ++h) {
    const int g = t.opposite[h];
    if (g < h) continue;
    const int f = h / 3, k = h % 3;
    for (int v : {mesh.faces[f][k], mesh.faces[f][(k + 1) % 3]}) {
      parent[find_root(parent, corner_of(f, v))] = find_root(parent, corner_of(g / 3, v));
    }
  }
  std::vector<int> first(mesh.vertices.size(), -1);
  std::vector<char> bad(mesh.vertices.size(), 0);
  for (int c = 0; c < 3 * nf; ++c) {
    const int v = mesh.faces[c / 3][c % 3];
    const int r = find_root(parent, c);
    if (first[v] < 0) {
      first[v] = r;
    } else if (first[v] != r && !bad[v]) {
      bad[v] = 1;
      if (t.nonmanifold_vertices++ == 0) t.nonmanifold_vertex_example = v;
    }
  }
  return t;
}

}  // namespace detail

namespace {

using detail::num_str;
using detail::point_str;
using detail::reject;

// Edges whose two faces turn back on each other (ValidationReport::folded_edges), with a warning naming the
// first. hand.off has two, a turned-over sliver pair near one finger: same-triangulation and FEM leaves met
// the input there (docs/mapping.md).
int count_folded_edges(const SurfaceMesh& mesh, std::vector<std::string>& warnings) {
  std::vector<Vec3> normal(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) normal[f] = face_normal(mesh, mesh.faces[f]).normalized();
  std::map<std::pair<int, int>, int> first_face;
  int folded = 0;
  Vec3 example = Vec3::Zero();
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces[f][k], b = mesh.faces[f][(k + 1) % 3];
      const auto [it, inserted] = first_face.emplace(std::minmax(a, b), f);
      if (inserted || !(normal[it->second].dot(normal[f]) < -0.9)) continue;
      if (folded++ == 0) example = 0.5 * (mesh.vertices[a] + mesh.vertices[b]);
    }
  }
  if (folded > 0) {
    warnings.push_back(std::to_string(folded) + " folded edges (the two faces turn back on each other, normals " +
                       "at more than 154 degrees, e.g. near " + point_str(example) +
                       "): the first leaves may cross the input there");
  }
  return folded;
}

}  // namespace

ValidationReport validate(SurfaceMesh& mesh, const ValidationOptions& options, TextureCoords* texture) {
  ValidationReport report;
  detail::CornerUv* uv = texture && !texture->face.empty() ? &texture->face : nullptr;
  if (uv && uv->size() != mesh.faces.size()) {
    throw UsageError("texture coordinates have " + std::to_string(uv->size()) + " faces but the mesh has " +
                     std::to_string(mesh.faces.size()));
  }
  if (mesh.faces.empty()) reject("the mesh is empty (no faces)");
  {
    ScopedTimer timer(report.stats, "validate.topology");
    const long nv = long(mesh.vertices.size());
    for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
      for (int v : mesh.faces[i]) {
        if (v < 0 || v >= nv) {
          reject("face " + std::to_string(i) + " uses vertex " + std::to_string(v) + ", out of range 0.." +
                 std::to_string(nv - 1));
        }
      }
    }
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      if (!mesh.vertices[i].allFinite())
        reject("vertex " + std::to_string(i) + " has a non-finite coordinate");
    }
    int repeated = 0, duplicates = 0;
    detail::clean_faces(mesh.faces, uv, repeated, duplicates);
    if (repeated > 0) {
      report.degenerate_faces_removed += repeated;
      report.repairs.push_back("dropped " + std::to_string(repeated) + " faces that use one vertex twice");
    }
    if (duplicates > 0) {
      report.duplicate_faces_removed += duplicates;
      report.repairs.push_back("dropped " + std::to_string(duplicates) + " repeated copies of faces");
    }
    if (mesh.faces.empty()) reject("no face with three distinct vertices");
    report.unused_vertices_removed = detail::remove_unused_vertices(mesh);
    if (report.unused_vertices_removed > 0) {
      report.repairs.push_back("removed " + std::to_string(report.unused_vertices_removed) +
                               " vertices no face uses");
    }

    // Normalization divides by the size and subtracts the injection point: both must keep enough bits.
    const BoundingBox box = bounding_box(mesh);
    const double diagonal = box.diagonal();
    const double offset = (0.5 * (box.min + box.max)).norm();
    if (!(diagonal >= 1e-150) || diagonal > 1e150) {
      reject("bounding-box diagonal " + num_str(diagonal) +
             " is outside [1e-150, 1e150]: normalization would lose precision; rescale the input");
    }
    if (offset > 1e12 * diagonal) {
      reject("the mesh is " + num_str(diagonal) + " across but centred " + num_str(offset) +
             " from the origin (ratio above 1e12): its coordinates keep too few significant digits; "
             "translate it");
    }

    detail::merge_duplicate_positions(mesh, uv, report);
    const detail::Topology t = detail::analyze(mesh);
    if (t.boundary_edges > 0) {
      reject("not closed: " + std::to_string(t.boundary_edges) + " boundary edges (e.g. between vertices " +
             std::to_string(t.boundary_example[0]) + " and " + std::to_string(t.boundary_example[1]) +
             " at " + point_str(mesh.vertices[t.boundary_example[0]]) + ")");
    }
    if (t.nonmanifold_edges > 0) {
      reject(std::to_string(t.nonmanifold_edges) +
             " non-manifold edges shared by more than two faces (e.g. " +
             std::to_string(t.nonmanifold_example_faces) + " faces on the edge between vertices " +
             std::to_string(t.nonmanifold_example[0]) + " and " + std::to_string(t.nonmanifold_example[1]) +
             " at " + point_str(mesh.vertices[t.nonmanifold_example[0]]) + ")");
    }
    if (t.nonmanifold_vertices > 0) {
      reject(std::to_string(t.nonmanifold_vertices) +
             " non-manifold vertices where separate fans of faces meet (e.g. vertex " +
             std::to_string(t.nonmanifold_vertex_example) + " at " +
             point_str(mesh.vertices[t.nonmanifold_vertex_example]) + ")");
    }
    std::vector<int> component;
    report.components = detail::orient_consistently(mesh, uv, t, component, report);
    if (report.components > 1 && !options.allow_multiple_components) {
      std::vector<int> size(report.components, 0);
      for (int c : component) ++size[c];
      reject(std::to_string(report.components) + " connected components (face counts " +
             std::to_string(size[0]) + ", " + std::to_string(size[1]) +
             (report.components > 2 ? ", ..." : "") + "); the foliation needs one solid");
    }
    detail::orient_outward(mesh, uv, component, report.components, report);

    const double min_area = options.degenerate_area_ratio * diagonal * diagonal;
    int degenerate = 0;
    for (const Face& f : mesh.faces) degenerate += 0.5 * detail::twice_area(mesh, f) < min_area;
    if (degenerate > 0) {
      report.degenerate_faces_remaining = detail::remove_degenerate_faces(mesh, uv, 2 * min_area);
      detail::remove_unused_vertices(mesh);
      const int removed = degenerate - report.degenerate_faces_remaining;
      report.degenerate_faces_removed += removed;
      if (removed > 0) {
        report.repairs.push_back("removed " + std::to_string(removed) +
                                 " near-zero-area faces by edge collapses and flips (area below " +
                                 num_str(options.degenerate_area_ratio) + " x diagonal^2)");
      }
      if (report.degenerate_faces_remaining > 0) {
        report.warnings.push_back(std::to_string(report.degenerate_faces_remaining) +
                                  " near-zero-area faces could not be removed safely (area below " +
                                  num_str(options.degenerate_area_ratio) + " x diagonal^2)");
      }
    }

    if (options.flatten_folds) detail::flatten_input_folds(mesh, options, diagonal, report);
    report.folded_edges = count_folded_edges(mesh, report.warnings);

    report.volume = enclosed_volume(mesh);
    if (!(report.volume > options.degenerate_area_ratio * diagonal * diagonal * diagonal)) {
      reject("the surface encloses no volume (" + num_str(report.volume) +
             " for a bounding-box diagonal of " + num_str(diagonal) + ")");
    }
  }

  if (options.check_self_intersections) {
    ScopedTimer timer(report.stats, "validate.self_intersections");
    const detail::SelfIntersections s = detail::find_self_intersections(mesh, options.interrupter);
    report.self_intersections_checked = true;
    if (s.pairs > 0) {
      const Face& a = mesh.faces[s.example_first];
      reject("self-intersecting: " + std::to_string(s.pairs) + " pairs of faces intersect (e.g. faces " +
             std::to_string(s.example_first) + " and " + std::to_string(s.example_second) + " near " +
             point_str((mesh.vertices[a[0]] + mesh.vertices[a[1]] + mesh.vertices[a[2]]) / 3.0) + ")");
    }
  }

  report.vertices = int(mesh.vertices.size());
  report.faces = int(mesh.faces.size());
  report.genus = genus(mesh);
  report.area = surface_area(mesh);
  report.bbox = bounding_box(mesh);
  report.stats.add_count("validate.faces", report.faces);
  return report;
}

}  // namespace foliate
