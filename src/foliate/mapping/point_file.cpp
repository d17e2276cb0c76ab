#include "foliate/mapping/point_file.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"

namespace foliate {

std::vector<Vec3> read_points_xyz(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in || std::filesystem::is_directory(path)) throw InputUnreadable(path.string() + ": cannot open point file");
  std::vector<Vec3> points;
  std::string line;
  for (long number = 1; std::getline(in, line); ++number) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream s(line);
    Vec3 p;
    std::string rest;
    if (!(s >> p.x() >> p.y() >> p.z()) || (s >> rest) || !p.allFinite()) {
      throw InvalidInput(path.string() + ": line " + std::to_string(number) + " is not three finite numbers");
    }
    points.push_back(p);
  }
  if (in.bad()) throw IoError(path.string() + ": reading failed");
  return points;
}

void write_points_xyz(const std::filesystem::path& path, const std::vector<Vec3>& points) {
  write_file_atomically(path, [&](std::ostream& out) {
    char buf[96];
    for (const Vec3& p : points) {
      if (!p.allFinite()) {
        out << "nan nan nan\n";
        continue;
      }
      std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", p.x(), p.y(), p.z());
      out << buf;
    }
  });
}

}  // namespace foliate
