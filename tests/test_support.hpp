#pragma once
// Helpers shared by the tests: where the real meshes are, and a scratch folder.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace foliate::test {

/// Path of a real CGAL mesh unpacked by scripts/setup (data/meshes/NAME).
inline std::filesystem::path real_mesh(const std::string& name) {
  return std::filesystem::path(FOLIATE_DATA_DIR) / "meshes" / name;
}

/// A fresh empty scratch folder for one test.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::path(FOLIATE_TEST_TMP) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The whole content of a file (the test fails when it cannot be opened).
inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace foliate::test
