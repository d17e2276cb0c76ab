#pragma once
// Reading a finished run folder back (report.json and its leaf files), for `foliate render` and tools
// that post-process runs.
#include <filesystem>
#include <string>
#include <vector>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct RunFolder {
  std::string input;    ///< as recorded in the report
  std::string backend;  ///< fem or levelset
  Vec3 injection_point = Vec3::Zero();
  std::vector<SurfaceMesh> leaves;  ///< outermost to innermost; leaves[0] is the input boundary
  std::vector<double> volumes;      ///< enclosed original volume per leaf, from the report
};

/// Reads `dir`/report.json (schema 1) and every leaf file it names. Throws InputUnreadable when the folder
/// or a file is missing, InvalidInput when the report is malformed or of another schema.
RunFolder read_run_folder(const std::filesystem::path& dir);

}  // namespace foliate
