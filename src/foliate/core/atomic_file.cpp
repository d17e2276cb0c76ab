#include "foliate/core/atomic_file.hpp"

#include <fstream>
#include <random>

#include "foliate/core/errors.hpp"

namespace foliate {

void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write) {
  namespace fs = std::filesystem;
  std::random_device rd;
  const fs::path tmp = path.parent_path() / ("." + path.filename().string() + ".tmp" + std::to_string(rd()));
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw OutputError("cannot create " + path.string());
  try {
    write(out);
    out.flush();
    if (!out) throw IoError("writing " + path.string() + " failed");
    out.close();
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw IoError("cannot move the finished file to " + path.string() + ": " + ec.message());
  } catch (...) {
    out.close();
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

}  // namespace foliate
