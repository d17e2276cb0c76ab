#pragma once
// What a mesh reader promises about a mesh it returns, checked by the fuzz targets (fuzz_reader.cpp) and by
// the replay of their seeds and regressions in the test suite (test_fuzz_inputs.cpp): every face indexes an
// existing vertex, every coordinate is finite, and texture corners, when present, match the faces.
#include <cmath>
#include <string>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate::fuzz {

/// Empty when `mesh` (and `uv`, if given) keeps the promises, otherwise the first promise it breaks.
inline std::string broken_promise(const SurfaceMesh& mesh, const TextureCoords* uv = nullptr) {
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!mesh.vertices[i].allFinite()) return "vertex " + std::to_string(i) + " has a non-finite coordinate";
  }
  const long long nv = (long long)mesh.vertices.size();
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    for (int v : mesh.faces[i]) {
      if (v < 0 || v >= nv) return "face " + std::to_string(i) + " uses vertex " + std::to_string(v);
    }
  }
  if (!uv || uv->face.empty()) return "";
  if (uv->face.size() != mesh.faces.size()) {
    return std::to_string(uv->face.size()) + " textured faces for " + std::to_string(mesh.faces.size()) +
           " faces";
  }
  for (std::size_t i = 0; i < uv->uv.size(); ++i) {
    if (!uv->uv[i].allFinite()) return "texture coordinate " + std::to_string(i) + " is not finite";
  }
  const long long nt = (long long)uv->uv.size();
  for (std::size_t i = 0; i < uv->face.size(); ++i) {
    for (int t : uv->face[i]) {
      if (t < 0 || t >= nt) return "face " + std::to_string(i) + " uses texture coordinate " + std::to_string(t);
    }
  }
  return "";
}

}  // namespace foliate::fuzz
