// Replays the fuzz targets' inputs through read_mesh: every seed and every regression (an input that once
// crashed a reader or broke a promise) under tests/input/fuzz/<format>/. A seed named valid_* must read,
// broken_* must be rejected with InvalidInput; a regression may go either way, but only as a typed error or
// a mesh that keeps the promises of fuzz/reader_promises.hpp.
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "foliate/core/errors.hpp"
#include "foliate/input/io.hpp"
#include "fuzz/reader_promises.hpp"

using namespace foliate;
namespace fs = std::filesystem;

namespace {

const fs::path fuzz_dir = fs::path(FOLIATE_SOURCE_DIR) / "tests" / "input" / "fuzz";
const std::vector<std::string> formats = {"off", "obj", "ply", "stl"};

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file()) files.push_back(entry.path());
  return files;
}

/// Reads `path`; returns "read" or "rejected" after checking the result keeps the readers' promises.
std::string replay(const fs::path& path) {
  INFO(path.string());
  TextureCoords uv;
  SurfaceMesh mesh;
  try {
    mesh = read_mesh(path, &uv);
  } catch (const InvalidInput& e) {
    INFO(e.what());
    CHECK(std::string(e.what()).find('\n') == std::string::npos);
    return "rejected";
  }
  CHECK_FALSE(mesh.faces.empty());
  CHECK(fuzz::broken_promise(mesh, &uv) == "");
  return "read";
}

}  // namespace

TEST_CASE("every fuzz seed reads or is rejected as its name says", "[input][fuzz]") {
  std::map<std::string, int> valid, broken;
  for (const std::string& format : formats) {
    for (const fs::path& path : files_in(fuzz_dir / format / "seeds")) {
      INFO(path.string());
      // read_mesh picks the reader by extension: a seed filed under the wrong format would test the wrong one.
      REQUIRE(path.extension() == "." + format);
      const std::string name = path.filename().string();
      const bool expect_valid = name.rfind("valid_", 0) == 0;
      REQUIRE((expect_valid || name.rfind("broken_", 0) == 0));
      CHECK(replay(path) == (expect_valid ? "read" : "rejected"));
      ++(expect_valid ? valid : broken)[format];
    }
  }
  // At least two of each kind per format, so the replay cannot pass on a missing folder.
  for (const std::string& format : formats) {
    INFO(format);
    CHECK(valid[format] >= 2);
    CHECK(broken[format] >= 2);
  }
}

TEST_CASE("every fuzz regression keeps the readers' promises", "[input][fuzz]") {
  int replayed = 0;
  for (const std::string& format : formats) {
    for (const fs::path& path : files_in(fuzz_dir / format / "regressions")) {
      INFO(path.string());
      REQUIRE(path.extension() == "." + format);
      replay(path);
      ++replayed;
    }
  }
  // The committed regressions (6 inputs): a missing or renamed folder must not pass on nothing.
  CHECK(replayed >= 6);
}
