#pragma once
// Point files of the map command: .xyz, one point per line as three numbers separated by white space.
#include <filesystem>
#include <vector>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

/// Reads an .xyz file; blank lines and lines starting with '#' are skipped. Throws InputUnreadable (missing),
/// InvalidInput (a line that is not three finite numbers, naming the line).
std::vector<Vec3> read_points_xyz(const std::filesystem::path& path);

/// Writes one line per point ("nan nan nan" for a non-finite one, so lines match the input's), atomically.
void write_points_xyz(const std::filesystem::path& path, const std::vector<Vec3>& points);

}  // namespace foliate
