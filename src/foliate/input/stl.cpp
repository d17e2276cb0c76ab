// STL: a triangle soup; vertices are merged by exact position (-0 and +0 are the same position).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "foliate/input/detail/binary.hpp"
#include "foliate/input/detail/formats.hpp"
#include "foliate/input/detail/text.hpp"

namespace foliate::detail {

namespace fs = std::filesystem;

namespace {

struct PositionHash {
  std::size_t operator()(const Vec3& p) const {
    std::size_t h = 1469598103934665603ull;
    for (int k = 0; k < 3; ++k) {
      const double v = p[k] == 0.0 ? 0.0 : p[k];
      std::uint64_t u;
      std::memcpy(&u, &v, 8);
      h = (h ^ u) * 1099511628211ull;
      h ^= h >> 29;
    }
    return h;
  }
};
struct PositionEqual {
  bool operator()(const Vec3& a, const Vec3& b) const { return a == b; }
};

class VertexMerger {
 public:
  explicit VertexMerger(SurfaceMesh& mesh, std::size_t expected) : mesh_(mesh) { index_.reserve(expected); }
  int add(const Vec3& p) {
    const auto [it, inserted] = index_.emplace(p, int(mesh_.vertices.size()));
    if (inserted) mesh_.vertices.push_back(p);
    return it->second;
  }

 private:
  SurfaceMesh& mesh_;
  std::unordered_map<Vec3, int, PositionHash, PositionEqual> index_;
};

SurfaceMesh read_stl_binary(const fs::path& path, std::string_view data) {
  if (data.size() < 84)
    fail(path, "", "binary STL shorter than its 84-byte header (" + std::to_string(data.size()) + " bytes)");
  std::uint32_t n = 0;
  for (int k = 3; k >= 0; --k) n = (n << 8) | (unsigned char)data[80 + k];
  const std::uint64_t need = 84 + 50ull * n;
  if (need != data.size()) {
    fail(path, "header",
         "binary STL declares " + std::to_string(n) + " triangles, which need " + std::to_string(need) +
             " bytes, but the file has " + std::to_string(data.size()) +
             (need > data.size() ? " (truncated)" : " (extra data after the last triangle)"));
  }
  SurfaceMesh mesh;
  mesh.faces.reserve(n);
  VertexMerger merger(mesh, std::size_t(n) / 2 + 3);
  ByteReader in(data, 84, false);
  for (std::uint32_t t = 0; t < n; ++t) {
    double v = 0;
    for (int k = 0; k < 3; ++k) in.read(PlyType::Float32, v);  // the normal, recomputed from the vertices
    Face f;
    for (int c = 0; c < 3; ++c) {
      Vec3 p = Vec3::Zero();
      for (int k = 0; k < 3; ++k) {
        in.read(PlyType::Float32, p[k]);
        if (!std::isfinite(p[k]))
          fail(path, "triangle " + std::to_string(t) + " (byte " + std::to_string(84 + 50ull * t) + ")",
               "non-finite coordinate");
      }
      f[c] = merger.add(p);
    }
    in.read(PlyType::UInt16, v);
    mesh.faces.push_back(f);
  }
  return mesh;
}

SurfaceMesh read_stl_ascii(const fs::path& path, std::string_view text) {
  SurfaceMesh mesh;
  VertexMerger merger(mesh, text.size() / 200 + 3);
  LineReader lines(text, 0, 1);
  std::string_view line, tok;
  enum class State { Outside, Solid, Facet, Loop, EndLoop } state = State::Outside;
  std::vector<int> poly;
  long facet_line = 0;
  while (lines.next(line, false)) {
    const std::string where = at_line(lines.line());
    Tokens t(line);
    t.next(tok);
    auto expect = [&](bool ok, const char* wanted) {
      if (!ok) fail(path, where, std::string("expected ") + wanted + ", found '" + printable(line) + "'");
    };
    switch (state) {
      case State::Outside:
        expect(tok == "solid", "'solid'");
        state = State::Solid;
        break;
      case State::Solid:
        if (tok == "endsolid") {
          state = State::Outside;
        } else {
          expect(tok == "facet", "'facet' or 'endsolid'");
          facet_line = lines.line();
          state = State::Facet;
        }
        break;
      case State::Facet:
        expect(tok == "outer" && t.next(tok) && tok == "loop", "'outer loop'");
        poly.clear();
        state = State::Loop;
        break;
      case State::Loop:
        if (tok == "endloop") {
          if (poly.size() < 3)
            fail(path, where, "facet with " + std::to_string(poly.size()) + " < 3 vertices");
          add_fan(mesh.faces, poly);
          state = State::EndLoop;
        } else {
          expect(tok == "vertex", "'vertex' or 'endloop'");
          poly.push_back(merger.add(read_point(t, path, where, "vertex")));
        }
        break;
      case State::EndLoop:
        expect(tok == "endfacet", "'endfacet'");
        state = State::Solid;
        break;
    }
  }
  if (state != State::Outside) {
    fail(path, at_line(lines.line()),
         state == State::Solid
             ? "the file ends without 'endsolid' (truncated?)"
             : "the file ends inside the facet started at " + at_line(facet_line) + " (truncated)");
  }
  return mesh;
}

}  // namespace

SurfaceMesh read_stl(const fs::path& path, std::string_view data) {
  // "solid" starts ASCII files, but some binary writers put it in their header too: ASCII only if the
  // start of the file is text and the binary size relation does not hold.
  std::string_view start = data.substr(0, 1024);
  while (!start.empty() && (is_blank(start.front()) || start.front() == '\n')) start.remove_prefix(1);
  bool text = start.substr(0, 5) == "solid";
  for (char c : data.substr(0, 1024)) {
    if (!(c == '\n' || c == '\r' || c == '\t' || (c >= 32 && c < 127))) text = false;
  }
  if (text && data.size() >= 84) {
    std::uint32_t n = 0;
    for (int k = 3; k >= 0; --k) n = (n << 8) | (unsigned char)data[80 + k];
    if (84 + 50ull * n == data.size()) text = false;
  }
  return text ? read_stl_ascii(path, data) : read_stl_binary(path, data);
}

void write_stl(std::ostream& os, const SurfaceMesh& mesh) {
  BlockWriter w(os);
  std::string& s = w.buffer();
  std::string header = "binary STL written by foliate";
  header.resize(80, ' ');
  s += header;
  put_le(s, std::uint32_t(mesh.faces.size()));
  for (const Face& f : mesh.faces) {
    const Vec3& a = mesh.vertices[f[0]];
    const Vec3& b = mesh.vertices[f[1]];
    const Vec3& c = mesh.vertices[f[2]];
    Vec3 n = (b - a).cross(c - a);
    if (n.norm() > 0) n.normalize();
    for (int k = 0; k < 3; ++k) put_le(s, float(n[k]));
    for (const Vec3* p : {&a, &b, &c}) {
      for (int k = 0; k < 3; ++k) put_le(s, float((*p)[k]));
    }
    put_le(s, std::uint16_t(0));
    w.maybe_flush();
  }
  w.flush();
}

}  // namespace foliate::detail
