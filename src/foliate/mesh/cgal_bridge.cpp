#include "foliate/mesh/cgal_bridge.hpp"

#include <vector>

#include "foliate/core/errors.hpp"

namespace foliate {

CgalMesh to_cgal_mesh(const SurfaceMesh& mesh, const std::string& what) {
  return to_cgal_mesh(mesh.vertices, mesh.faces, what);
}

CgalMesh to_cgal_mesh(const std::vector<Vec3>& vertices, const std::vector<Face>& faces, const std::string& what) {
  CgalMesh sm;
  sm.reserve(CgalMesh::size_type(vertices.size()), CgalMesh::size_type(3 * faces.size() / 2),
             CgalMesh::size_type(faces.size()));
  for (const Vec3& p : vertices) sm.add_vertex(CgalKernel::Point_3(p.x(), p.y(), p.z()));
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const Face& f = faces[i];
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

}  // namespace foliate
