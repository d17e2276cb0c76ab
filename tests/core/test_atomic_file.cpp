#include <catch2/catch.hpp>
#include <fstream>
#include <stdexcept>

#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"
#include "test_support.hpp"

using namespace foliate;
namespace fs = std::filesystem;

namespace {
int entries(const fs::path& dir) { return int(std::distance(fs::directory_iterator(dir), fs::directory_iterator())); }
}  // namespace

TEST_CASE("files are written whole or not at all", "[core]") {
  const fs::path dir = test::scratch_dir("atomic_file");
  const fs::path f = dir / "a.txt";
  write_file_atomically(f, [](std::ostream& o) { o << "first"; });
  REQUIRE(test::read_file(f) == "first");
  REQUIRE_THROWS_AS(write_file_atomically(f, [](std::ostream& o) {
                      o << "partial";
                      throw std::runtime_error("writer failed");
                    }),
                    std::runtime_error);
  REQUIRE(test::read_file(f) == "first");  // the old content survives a failed write
  REQUIRE(entries(dir) == 1);       // and no temporary file is left behind
  REQUIRE_THROWS_AS(write_file_atomically(dir / "missing" / "b.txt", [](std::ostream& o) { o << "x"; }), OutputError);
}

TEST_CASE("folders are replaced whole, and kept when the new one fails", "[core]") {
  const fs::path root = test::scratch_dir("atomic_folder");
  const fs::path target = root / "run";
  write_folder_atomically(target, [](const fs::path& s) { std::ofstream(s / "one.txt") << "1"; });
  REQUIRE(test::read_file(target / "one.txt") == "1");
  write_folder_atomically(target, [](const fs::path& s) { std::ofstream(s / "two.txt") << "2"; });
  REQUIRE_FALSE(fs::exists(target / "one.txt"));  // never a mix of two writes
  REQUIRE(test::read_file(target / "two.txt") == "2");
  REQUIRE_THROWS_AS(write_folder_atomically(target,
                                            [](const fs::path& s) {
                                              std::ofstream(s / "three.txt") << "3";
                                              throw SolverError("failed half-way");
                                            }),
                    SolverError);
  REQUIRE(test::read_file(target / "two.txt") == "2");
  REQUIRE(entries(root) == 1);  // no staging or old folder left beside it
}
