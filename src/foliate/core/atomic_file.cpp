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

void write_folder_atomically(const std::filesystem::path& target_dir,
                             const std::function<void(const std::filesystem::path& staging)>& fill) {
  namespace fs = std::filesystem;
  // "out/" names the folder out: lexically_normal keeps the trailing separator as an empty file name.
  fs::path target = fs::absolute(target_dir).lexically_normal();
  if (target.filename().empty()) target = target.parent_path();
  std::random_device rd;
  const fs::path staging = target.parent_path() / ("." + target.filename().string() + ".staging" + std::to_string(rd()));
  std::error_code ec;
  if (!fs::create_directory(staging, ec)) throw OutputError("cannot create " + staging.string() + ": " + ec.message());
  try {
    fill(staging);
    fs::path old;
    if (fs::exists(target)) {
      old = target.parent_path() / ("." + target.filename().string() + ".old" + std::to_string(rd()));
      fs::rename(target, old);
    }
    fs::rename(staging, target, ec);
    if (ec) {
      if (!old.empty()) fs::rename(old, target);  // put the previous folder back under its name
      throw OutputError("cannot move the finished folder to " + target.string() + ": " + ec.message());
    }
    if (!old.empty()) fs::remove_all(old);
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(staging, ec);
    throw OutputError(std::string("cannot write ") + target.string() + ": " + e.what());
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
}

}  // namespace foliate
