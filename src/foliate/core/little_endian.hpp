#pragma once
// The byte order of foliate's binary files (PLY, STL, the ParaView .vtp blocks, the viewer's arrays):
// little endian on every machine.
#include <cstdint>
#include <cstring>
#include <string>

namespace foliate {

/// Appends the little-endian bytes of a scalar of at most 8 bytes.
template <class T>
inline void put_le(std::string& out, T value) {
  static_assert(sizeof(T) <= 8, "put_le: scalars of at most 8 bytes");
  std::uint64_t u = 0;
  std::memcpy(&u, &value, sizeof(T));
  for (std::size_t k = 0; k < sizeof(T); ++k) out += char((u >> (8 * k)) & 0xff);
}

}  // namespace foliate
