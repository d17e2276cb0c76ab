#pragma once
// SHA-256 (FIPS 180-4), so that report.json names the exact input file a run read (`input_sha256`, the digest
// `sha256sum` prints).
#include <filesystem>
#include <string>

namespace foliate {

/// Lowercase hex digest of `bytes`.
std::string sha256_hex(const std::string& bytes);

/// The same of a file's contents, read in blocks; throws InputUnreadable when it cannot be read.
std::string file_sha256(const std::filesystem::path& path);

}  // namespace foliate
