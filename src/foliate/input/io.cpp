#include "foliate/input/io.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/input/detail/formats.hpp"
#include "foliate/input/detail/text.hpp"

namespace foliate {
namespace {

namespace fs = std::filesystem;
using detail::fail;

std::string extension_of(const fs::path& path) { return detail::lower(path.extension().string()); }

}  // namespace

SurfaceMesh read_mesh(const fs::path& path, TextureCoords* uv, const ReadOptions& options) {
  const std::string ext = extension_of(path);
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {
    throw InputUnreadable(path.string() + ": cannot be accessed: " + ec.message());
  }
  if (!fs::exists(status)) throw InputUnreadable(path.string() + ": no such file");
  if (fs::is_directory(status)) throw InputUnreadable(path.string() + ": is a folder, not a mesh file");
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl") {
    throw UsageError(path.string() + ": unknown mesh format '" + ext + "' (read: .obj .off .ply .stl)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputUnreadable(path.string() + ": cannot be opened: " + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0) throw InputUnreadable(path.string() + ": cannot determine the file size");
  if (size == 0) fail(path, "", "the file is empty");
  if (std::uint64_t(size) > options.max_file_bytes) {
    fail(path, "",
         "the file has " + std::to_string(size) + " bytes, more than the limit of " +
             std::to_string(options.max_file_bytes) + " (ReadOptions::max_file_bytes)");
  }
  std::string data(std::size_t(size), '\0');
  in.read(data.data(), size);
  if (in.gcount() != size)
    throw IoError(path.string() + ": reading failed after " + std::to_string(in.gcount()) + " bytes");

  if (uv) *uv = TextureCoords{};
  SurfaceMesh mesh = ext == ".off"   ? detail::read_off(path, data)
                     : ext == ".obj" ? detail::read_obj(path, data, uv)
                     : ext == ".ply" ? detail::read_ply(path, data)
                                     : detail::read_stl(path, data);
  if (mesh.faces.empty()) fail(path, "", "contains no faces");
  return mesh;
}

void write_mesh(const fs::path& path, const SurfaceMesh& mesh, const TextureCoords* uv) {
  const std::string ext = extension_of(path);
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl") {
    throw UsageError(path.string() + ": unknown mesh format '" + ext + "' (write: .obj .off .ply .stl)");
  }
  if (uv && !uv->face.empty() && uv->face.size() != mesh.faces.size()) {
    throw UsageError(path.string() + ": texture coordinates have " + std::to_string(uv->face.size()) +
                     " faces but the mesh has " + std::to_string(mesh.faces.size()));
  }
  write_file_atomically(path, [&](std::ostream& os) {
    if (ext == ".off")
      detail::write_off(os, mesh);
    else if (ext == ".obj")
      detail::write_obj(os, mesh, uv);
    else if (ext == ".ply")
      detail::write_ply(os, mesh);
    else
      detail::write_stl(os, mesh);
  });
}

}  // namespace foliate
