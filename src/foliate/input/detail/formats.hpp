#pragma once
// One reader and one writer per format (off.cpp, obj.cpp, ply.cpp, stl.cpp); io.cpp picks them by extension.
// Readers take the whole file's bytes and throw InvalidInput with the file and the place of the defect.
#include <filesystem>
#include <ostream>
#include <string_view>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate::detail {

SurfaceMesh read_off(const std::filesystem::path& path, std::string_view text);
SurfaceMesh read_obj(const std::filesystem::path& path, std::string_view text, TextureCoords* uv);
SurfaceMesh read_ply(const std::filesystem::path& path, std::string_view data);
SurfaceMesh read_stl(const std::filesystem::path& path, std::string_view data);

void write_off(std::ostream& os, const SurfaceMesh& mesh);
void write_obj(std::ostream& os, const SurfaceMesh& mesh, const TextureCoords* uv);
void write_ply(std::ostream& os, const SurfaceMesh& mesh);
void write_stl(std::ostream& os, const SurfaceMesh& mesh);

}  // namespace foliate::detail
