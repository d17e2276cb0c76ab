#pragma once
// Guarded mesh reading and atomic writing. The parsers are our own: the readers of CGAL and OpenMesh
// allocate tens of GB on a header that lies about its counts and silently drop faces with bad indices
// (method notes, section 6). Every count is checked against the file size before anything is allocated,
// every coordinate for finiteness and every index for range. docs/input.md lists the guards.
#include <cstdint>
#include <filesystem>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct ReadOptions {
  /// Files larger than this are rejected (InvalidInput) before they are read into memory.
  std::uint64_t max_file_bytes = 4ull << 30;
};

/// Reads OBJ, OFF, PLY (ASCII, binary little and big endian) and STL (ASCII and binary), chosen by the
/// extension (case-insensitive). Polygons are fan-triangulated (v0, vi, vi+1). STL vertices are merged by
/// exact position so the triangle soup becomes a connected mesh. `uv` (optional) receives the OBJ texture
/// coordinates (vt, f v/vt) and the first mtllib / usemtl; uv->face is filled only when every face has
/// texture indices. Throws
///   InputUnreadable  the file is missing, a folder, or cannot be opened;
///   UsageError       the extension is not one of .obj .off .ply .stl;
///   InvalidInput     empty file, too large, counts the file cannot hold, non-finite coordinates, indices
///                    out of range, truncated data, more or fewer items than the header declares, no faces;
///   IoError          reading failed part-way.
/// Every message is one line: the file, the problem, and where (line number, element index or byte offset).
SurfaceMesh read_mesh(const std::filesystem::path& path, TextureCoords* uv = nullptr,
                      const ReadOptions& = {});

/// Writes by extension: .ply (binary little endian, double coordinates), .obj (with `uv` if given: vt and
/// f v/vt, mtllib, usemtl), .off, .stl (binary; float32, as the format defines). Text formats print the
/// shortest decimal that reads back to the same double. Atomic (core/atomic_file.hpp).
/// Throws UsageError for another extension or a `uv` whose face count differs from the mesh's.
void write_mesh(const std::filesystem::path& path, const SurfaceMesh& mesh,
                const TextureCoords* uv = nullptr);

}  // namespace foliate
