#pragma once
// Outputs are written atomically: into a temporary file beside the target, then renamed over it,
// so a crash or an error never leaves a half-written file under the final name.
#include <filesystem>
#include <functional>
#include <ostream>

namespace foliate {

/// Calls `write` on a binary stream to a temporary file in the target's folder, flushes, checks the
/// stream, and renames it to `path`. Throws OutputError when the file cannot be created, IoError when
/// writing fails; the temporary file is removed on any failure.
void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

/// Writes a whole folder atomically: `fill` populates a fresh staging folder beside `target`, which is then
/// renamed to `target`. An existing `target` is moved aside first and removed last (and put back if the
/// rename fails), so `target` is never a mix of two writes. The staging folder is removed on any failure.
/// Throws OutputError when a folder cannot be created or moved; whatever `fill` throws passes through.
void write_folder_atomically(const std::filesystem::path& target,
                             const std::function<void(const std::filesystem::path& staging)>& fill);

}  // namespace foliate
