#pragma once
// Binary scalars of the PLY and binary STL readers: the PLY scalar types and a reader with a fixed byte order
// that reports running past the end (a truncated file) instead of reading it.
#include <cstdint>
#include <cstring>
#include <string_view>

namespace foliate::detail {

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

inline int ply_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 0;
}

/// Reads binary values with a fixed byte order; running past the end is a truncated file.
class ByteReader {
 public:
  ByteReader(std::string_view data, std::size_t pos, bool big_endian)
      : data_(data), pos_(pos), big_(big_endian) {}
  bool read(PlyType t, double& out) {
    const int n = ply_size(t);
    if (data_.size() - pos_ < std::size_t(n)) return false;
    unsigned char b[8];
    for (int k = 0; k < n; ++k) b[k] = (unsigned char)data_[pos_ + (big_ ? n - 1 - k : k)];
    pos_ += n;
    std::uint64_t u = 0;
    for (int k = n - 1; k >= 0; --k) u = (u << 8) | b[k];
    switch (t) {
      case PlyType::Int8:
        out = double(std::int8_t(u));
        break;
      case PlyType::UInt8:
        out = double(std::uint8_t(u));
        break;
      case PlyType::Int16:
        out = double(std::int16_t(u));
        break;
      case PlyType::UInt16:
        out = double(std::uint16_t(u));
        break;
      case PlyType::Int32:
        out = double(std::int32_t(u));
        break;
      case PlyType::UInt32:
        out = double(std::uint32_t(u));
        break;
      case PlyType::Float32: {
        const std::uint32_t w = std::uint32_t(u);
        float f;
        std::memcpy(&f, &w, 4);
        out = f;
        break;
      }
      case PlyType::Float64:
        std::memcpy(&out, &u, 8);
        break;
    }
    return true;
  }
  std::size_t pos() const { return pos_; }

 private:
  std::string_view data_;
  std::size_t pos_;
  bool big_;
};

}  // namespace foliate::detail
