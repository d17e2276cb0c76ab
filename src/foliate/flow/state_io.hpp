#pragma once
// The binary form of a flow's stored state (flow/checkpoint.hpp): scalars little endian, doubles bit for bit
// (a resumed flow continues from exactly the numbers it stopped at), sizes as 64-bit counts. Every read is
// bounds-checked, so a truncated or corrupt state file is an InvalidInput, never a crash or a huge allocation.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "foliate/core/errors.hpp"
#include "foliate/core/little_endian.hpp"
#include "foliate/core/stats.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

class StateWriter {
 public:
  template <class T>
  std::enable_if_t<std::is_arithmetic_v<T>> put(T v) {
    put_le(bytes_, v);
  }
  void put(const std::string& s) {
    put(std::uint64_t(s.size()));
    bytes_ += s;
  }
  void put(const Vec3& v) {
    put(v.x());
    put(v.y());
    put(v.z());
  }
  template <class T, std::size_t N>
  void put(const std::array<T, N>& a) {
    for (const T& x : a) put(x);
  }
  template <class T>
  void put(const std::vector<T>& v) {
    put(std::uint64_t(v.size()));
    for (const T& x : v) put(x);
  }
  template <class K, class V>
  void put(const std::map<K, V>& m) {
    put(std::uint64_t(m.size()));
    for (const auto& [k, v] : m) {
      put(k);
      put(v);
    }
  }
  void put(const SurfaceMesh& m) {
    put(m.vertices);
    put(m.faces);
  }
  void put(const Stats& s) {
    put(s.seconds);
    put(s.counts);
  }
  /// Each in order: a writer and its reader name the same fields alike (StateReader::get_all).
  template <class... T>
  void put_all(const T&... v) {
    (put(v), ...);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class StateReader {
 public:
  /// `what` names the source in error messages (a file's path).
  StateReader(std::string bytes, std::string what) : bytes_(std::move(bytes)), what_(std::move(what)) {}

  template <class T>
  std::enable_if_t<std::is_arithmetic_v<T>> get(T& v) {
    need(sizeof(T));
    std::uint64_t u = 0;
    for (std::size_t k = 0; k < sizeof(T); ++k) u |= std::uint64_t(std::uint8_t(bytes_[at_ + k])) << (8 * k);
    std::memcpy(&v, &u, sizeof(T));
    at_ += sizeof(T);
  }
  template <class T>
  T get() {
    T v{};
    get(v);
    return v;
  }
  void get(std::string& s) {
    const std::uint64_t n = count(1);
    s.assign(bytes_, at_, n);
    at_ += n;
  }
  void get(Vec3& v) {
    get(v.x());
    get(v.y());
    get(v.z());
  }
  template <class T, std::size_t N>
  void get(std::array<T, N>& a) {
    for (T& x : a) get(x);
  }
  template <class T>
  void get(std::vector<T>& v) {
    // Every element takes at least one byte, so a count beyond what is left is corrupt, not an allocation.
    v.resize(count(1));
    for (T& x : v) get(x);
  }
  template <class K, class V>
  void get(std::map<K, V>& m) {
    m.clear();
    for (std::uint64_t n = count(2); n > 0; --n) {
      K k{};
      get(k);
      get(m[k]);
    }
  }
  void get(SurfaceMesh& m) {
    get(m.vertices);
    get(m.faces);
    for (const Face& f : m.faces)
      for (int v : f)
        if (v < 0 || std::size_t(v) >= m.vertices.size()) fail("a face names a vertex that does not exist");
  }
  void get(Stats& s) {
    get(s.seconds);
    get(s.counts);
  }
  /// Throws unless every byte was read.
  void expect_end() const {
    if (at_ != bytes_.size()) fail("it has " + std::to_string(bytes_.size() - at_) + " bytes more than expected");
  }
  template <class... T>
  void get_all(T&... v) {
    (get(v), ...);
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw InvalidInput(what_ + " is not a valid foliate state: " + why);
  }

 private:
  void need(std::size_t n) const {
    if (bytes_.size() - at_ < n) fail("it ends early");
  }
  std::uint64_t count(std::size_t min_bytes_each) {
    const std::uint64_t n = get<std::uint64_t>();
    if (n > (bytes_.size() - at_) / min_bytes_each) fail("a count exceeds the file");
    return n;
  }

  std::string bytes_;
  std::string what_;
  std::size_t at_ = 0;
};

}  // namespace foliate
