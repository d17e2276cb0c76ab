#include "foliate/mesh/detail/cgal_mesh.hpp"

#include <vector>

#include "foliate/core/errors.hpp"

namespace foliate::detail {

CgalMesh to_cgal_mesh(const SurfaceMesh& mesh, const std::string& what) {
  CgalMesh sm;
  sm.reserve(CgalMesh::size_type(mesh.vertices.size()), CgalMesh::size_type(3 * mesh.faces.size() / 2),
             CgalMesh::size_type(mesh.faces.size()));
  for (const Vec3& p : mesh.vertices) sm.add_vertex(CgalKernel::Point_3(p.x(), p.y(), p.z()));
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    const Face& f = mesh.faces[i];
    if (sm.add_face(CgalMesh::Vertex_index(f[0]), CgalMesh::Vertex_index(f[1]), CgalMesh::Vertex_index(f[2])) ==
        CgalMesh::null_face()) {
      throw InvalidInput(what + ": face " + std::to_string(i) +
                         " cannot be added (the mesh is not an oriented 2-manifold)");
    }
  }
  return sm;
}

SurfaceMesh from_cgal_mesh(const CgalMesh& sm, const std::string& what) {
  SurfaceMesh out;
  out.vertices.reserve(sm.number_of_vertices());
  std::vector<int> index(sm.num_vertices(), -1);
  for (const auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    index[v.idx()] = int(out.vertices.size());
    out.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  out.faces.reserve(sm.number_of_faces());
  for (const auto f : sm.faces()) {
    Face face;
    int k = 0;
    for (const auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (k == 3) throw SolverError(what + ": a face is not a triangle");
      face[k++] = index[v.idx()];
    }
    if (k != 3) throw SolverError(what + ": a face is not a triangle");
    out.faces.push_back(face);
  }
  return out;
}

}  // namespace foliate::detail
