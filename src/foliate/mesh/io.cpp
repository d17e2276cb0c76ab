#include "foliate/mesh/io.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <unordered_map>

#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"

namespace foliate {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------------------
// Errors: one line, "<file>: <where>: <problem>".

std::string printable(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 40)) out += (c >= 32 && c < 127) ? c : '?';
  if (s.size() > 40) out += "...";
  return out;
}

[[noreturn]] void fail(const fs::path& path, const std::string& where, const std::string& what) {
  throw InvalidInput(path.string() + ": " + (where.empty() ? "" : where + ": ") + what);
}

std::string at_line(long line) { return "line " + std::to_string(line); }

// ---------------------------------------------------------------------------------------------------------
// Text scanning: lines with '#' comments removed, split on blanks.

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

class LineReader {
 public:
  LineReader(std::string_view text, std::size_t start, long first_line)
      : text_(text), pos_(start), line_(first_line - 1) {}

  /// The next line that is not empty after stripping a `#` comment (when `comments`) and blanks.
  bool next(std::string_view& out, bool comments = true) {
    while (pos_ < text_.size()) {
      const std::size_t eol = text_.find('\n', pos_);
      const std::size_t stop = eol == std::string_view::npos ? text_.size() : eol;
      std::string_view line = text_.substr(pos_, stop - pos_);
      pos_ = stop == text_.size() ? stop : stop + 1;
      ++line_;
      if (comments) line = line.substr(0, line.find('#'));
      while (!line.empty() && is_blank(line.front())) line.remove_prefix(1);
      while (!line.empty() && is_blank(line.back())) line.remove_suffix(1);
      if (!line.empty()) {
        out = line;
        return true;
      }
    }
    return false;
  }
  long line() const { return line_; }
  std::size_t remaining_bytes() const { return text_.size() - pos_; }

 private:
  std::string_view text_;
  std::size_t pos_;
  long line_;
};

class Tokens {
 public:
  explicit Tokens(std::string_view s) : rest_(s) {}
  bool next(std::string_view& tok) {
    while (!rest_.empty() && is_blank(rest_.front())) rest_.remove_prefix(1);
    if (rest_.empty()) return false;
    std::size_t n = 0;
    while (n < rest_.size() && !is_blank(rest_[n])) ++n;
    tok = rest_.substr(0, n);
    rest_.remove_prefix(n);
    return true;
  }
  bool done() {
    std::string_view t;
    Tokens copy = *this;
    return !copy.next(t);
  }

 private:
  std::string_view rest_;
};

bool parse_double(std::string_view tok, double& v) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  return r.ec == std::errc() && r.ptr == tok.data() + tok.size();
}

bool parse_int(std::string_view tok, long long& v) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  return r.ec == std::errc() && r.ptr == tok.data() + tok.size();
}

/// Three finite coordinates from the front of `tokens`; `what` names the item for the message.
Vec3 read_point(Tokens& tokens, const fs::path& path, const std::string& where, const std::string& what) {
  Vec3 p;
  for (int k = 0; k < 3; ++k) {
    std::string_view tok;
    if (!tokens.next(tok)) fail(path, where, what + " has fewer than 3 coordinates");
    if (!parse_double(tok, p[k]) || !std::isfinite(p[k])) {
      fail(path, where, what + " has a coordinate '" + printable(tok) + "' that is not a finite number");
    }
  }
  return p;
}

void add_fan(std::vector<Face>& faces, const std::vector<int>& poly) {
  for (std::size_t i = 1; i + 1 < poly.size(); ++i) faces.push_back({poly[0], poly[i], poly[i + 1]});
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

// ---------------------------------------------------------------------------------------------------------
// OFF: [C][N][ST]OFF header (or none), "V F E", V vertex lines (first 3 numbers used), F face lines
// "n i1 .. in [colour]". One item per line, as every writer we know does.

SurfaceMesh read_off(const fs::path& path, std::string_view text) {
  LineReader lines(text, 0, 1);
  std::string_view line;
  if (!lines.next(line)) fail(path, "", "contains only blanks and comments");
  Tokens tokens(line);
  std::string_view tok;
  tokens.next(tok);
  if (tok.size() >= 3 && tok.substr(tok.size() - 3) == "OFF") {
    const std::string_view prefix = tok.substr(0, tok.size() - 3);
    if (prefix.find('4') != std::string_view::npos || prefix.find('n') != std::string_view::npos) {
      fail(path, at_line(lines.line()), "unsupported OFF variant '" + printable(tok) + "' (only 3D is read)");
    }
    std::string_view rest;
    Tokens peek = tokens;
    if (peek.next(rest) && rest == "BINARY") fail(path, at_line(lines.line()), "binary OFF is not supported");
    if (tokens.done()) {
      if (!lines.next(line))
        fail(path, at_line(lines.line()), "the file ends before the vertex and face counts");
      tokens = Tokens(line);
    }
  } else {
    tokens = Tokens(line);  // headerless OFF: the counts come first
  }
  const long header_line = lines.line();
  long long counts[2];
  for (long long& c : counts) {
    if (!tokens.next(tok) || !parse_int(tok, c) || c < 0) {
      fail(path, at_line(header_line), "expected 'OFF' and the vertex, face and edge counts");
    }
  }
  const long long nv = counts[0], nf = counts[1];
  // Smallest possible lines: "0 0 0\n" per vertex and "3 0 0 0\n" per face; the last may lack its '\n'.
  const long double need = std::max(0.0L, 6.0L * nv + 8.0L * nf - 1);
  if (nv > std::numeric_limits<int>::max() || need > (long double)lines.remaining_bytes()) {
    fail(path, at_line(header_line),
         "header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
             " faces, which need at least " + std::to_string((unsigned long long)need) + " bytes, but only " +
             std::to_string(lines.remaining_bytes()) + " bytes follow");
  }
  SurfaceMesh mesh;
  mesh.vertices.reserve(std::size_t(nv));
  mesh.faces.reserve(std::size_t(nf));
  for (long long i = 0; i < nv; ++i) {
    if (!lines.next(line)) {
      fail(path, at_line(lines.line()),
           "the file ends after " + std::to_string(i) + " of the " + std::to_string(nv) +
               " vertices declared at " + at_line(header_line));
    }
    Tokens t(line);
    mesh.vertices.push_back(read_point(t, path, at_line(lines.line()), "vertex " + std::to_string(i)));
  }
  std::vector<int> poly;
  for (long long i = 0; i < nf; ++i) {
    if (!lines.next(line)) {
      fail(path, at_line(lines.line()),
           "the file ends after " + std::to_string(i) + " of the " + std::to_string(nf) +
               " faces declared at " + at_line(header_line));
    }
    const std::string where = at_line(lines.line());
    Tokens t(line);
    long long n = 0;
    if (!t.next(tok) || !parse_int(tok, n))
      fail(path, where, "face " + std::to_string(i) + ": bad vertex count");
    if (n < 3) fail(path, where, "face " + std::to_string(i) + " has " + std::to_string(n) + " < 3 vertices");
    if ((long double)n > (long double)line.size()) {
      fail(path, where,
           "face " + std::to_string(i) + " declares " + std::to_string(n) +
               " vertices, more than the line holds");
    }
    poly.clear();
    for (long long k = 0; k < n; ++k) {
      long long idx = 0;
      if (!t.next(tok))
        fail(path, where,
             "face " + std::to_string(i) + " lists fewer than its " + std::to_string(n) + " vertices");
      if (!parse_int(tok, idx))
        fail(path, where, "face " + std::to_string(i) + ": '" + printable(tok) + "' is not an index");
      if (idx < 0 || idx >= nv) {
        fail(path, where,
             "face " + std::to_string(i) + " uses vertex " + std::to_string(idx) + ", out of range 0.." +
                 std::to_string(nv - 1));
      }
      poly.push_back(int(idx));
    }
    add_fan(mesh.faces, poly);
  }
  if (lines.next(line)) {
    fail(path, at_line(lines.line()),
         "extra data after the " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
             " faces declared at " + at_line(header_line) + ": '" + printable(line) + "'");
  }
  return mesh;
}

// ---------------------------------------------------------------------------------------------------------
// OBJ: v, vt, f (v, v/vt, v//vn, v/vt/vn; negative = relative to the items read so far), mtllib, usemtl.
// Other statements (vn, o, g, s, l, p, ...) carry nothing the foliation uses and are skipped.

SurfaceMesh read_obj(const fs::path& path, std::string_view text, TextureCoords* uv) {
  SurfaceMesh mesh;
  TextureCoords tex;
  bool all_faces_textured = true;
  // Forward references (positive indices beyond the items read so far) are checked at the end.
  long long max_v = 0, max_vt = 0;
  long max_v_line = 0, max_vt_line = 0;
  std::vector<int> poly, poly_uv;
  LineReader lines(text, 0, 1);
  std::string_view line, tok;
  while (lines.next(line)) {
    const std::string where = at_line(lines.line());
    Tokens t(line);
    t.next(tok);
    if (tok == "v") {
      mesh.vertices.push_back(
          read_point(t, path, where, "vertex " + std::to_string(mesh.vertices.size() + 1)));
    } else if (tok == "vt") {
      Eigen::Vector2d q(0, 0);
      for (int k = 0; k < 2; ++k) {
        if (!t.next(tok)) {
          if (k == 1) break;  // "vt u" is legal: v defaults to 0
          fail(path, where, "texture coordinate without values");
        }
        if (!parse_double(tok, q[k]) || !std::isfinite(q[k])) {
          fail(path, where, "texture coordinate '" + printable(tok) + "' is not a finite number");
        }
      }
      tex.uv.push_back(q);
    } else if (tok == "f") {
      poly.clear();
      poly_uv.clear();
      bool textured = true;
      while (t.next(tok)) {
        const std::size_t slash = tok.find('/');
        const std::string_view vs = tok.substr(0, slash);
        std::string_view ts;
        if (slash != std::string_view::npos) {
          ts = tok.substr(slash + 1);
          ts = ts.substr(0, ts.find('/'));
        }
        auto resolve = [&](std::string_view s, long long count, const char* what, long long& max_ref,
                           long& max_line) {
          long long idx = 0;
          if (!parse_int(s, idx))
            fail(path, where,
                 std::string("face ") + what + " index '" + printable(s) + "' is not an integer");
          if (idx == 0) fail(path, where, std::string("face ") + what + " index 0 (OBJ indices start at 1)");
          if (idx < 0) {
            if (-idx > count) {
              fail(path, where,
                   std::string("face ") + what + " index " + std::to_string(idx) +
                       " reaches before the first of the " + std::to_string(count) + " items defined so far");
            }
            return int(count + idx);
          }
          if (idx > std::numeric_limits<int>::max())
            fail(path, where,
                 std::string("face ") + what + " index " + std::to_string(idx) + " is too large");
          if (idx > max_ref) {
            max_ref = idx;
            max_line = lines.line();
          }
          return int(idx - 1);
        };
        poly.push_back(resolve(vs, (long long)mesh.vertices.size(), "vertex", max_v, max_v_line));
        if (!ts.empty()) {
          poly_uv.push_back(resolve(ts, (long long)tex.uv.size(), "texture", max_vt, max_vt_line));
        } else {
          textured = false;
        }
      }
      if (poly.size() < 3) fail(path, where, "face with " + std::to_string(poly.size()) + " < 3 vertices");
      add_fan(mesh.faces, poly);
      all_faces_textured = all_faces_textured && textured;
      if (textured) add_fan(tex.face, poly_uv);
    } else if (tok == "mtllib" || tok == "usemtl") {
      std::string_view rest = line.substr(tok.size());
      while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
      std::string& slot = tok == "mtllib" ? tex.material_library : tex.material;
      if (slot.empty()) slot = std::string(rest);
    }
  }
  if (max_v > (long long)mesh.vertices.size()) {
    fail(path, at_line(max_v_line),
         "face uses vertex " + std::to_string(max_v) + " but the file defines " +
             std::to_string(mesh.vertices.size()));
  }
  if (max_vt > (long long)tex.uv.size()) {
    fail(path, at_line(max_vt_line),
         "face uses texture coordinate " + std::to_string(max_vt) + " but the file defines " +
             std::to_string(tex.uv.size()));
  }
  if (uv) {
    if (!all_faces_textured) tex.face.clear();
    *uv = std::move(tex);
  }
  return mesh;
}

// ---------------------------------------------------------------------------------------------------------
// PLY: ASCII or binary (either endianness). Elements "vertex" (x, y, z) and "face" (list vertex_indices or
// vertex_index); every other element and property is read past.

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

int ply_size(PlyType t) {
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

bool ply_type(std::string_view s, PlyType& t) {
  static const std::pair<const char*, PlyType> names[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& [name, type] : names) {
    if (s == name) {
      t = type;
      return true;
    }
  }
  return false;
}

bool ply_integral(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType count_type = PlyType::UInt8;
  PlyType type = PlyType::Float32;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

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

SurfaceMesh read_ply(const fs::path& path, std::string_view text) {
  LineReader header(text, 0, 1);
  std::string_view line, tok;
  if (!header.next(line, false) || line != "ply")
    fail(path, at_line(1), "not a PLY file (no 'ply' magic line)");
  enum class Format { Ascii, Little, Big } format = Format::Ascii;
  bool have_format = false, ended = false;
  std::vector<PlyElement> elements;
  while (header.next(line, false)) {
    const std::string where = at_line(header.line());
    Tokens t(line);
    t.next(tok);
    if (tok == "format") {
      t.next(tok);
      if (tok == "ascii")
        format = Format::Ascii;
      else if (tok == "binary_little_endian")
        format = Format::Little;
      else if (tok == "binary_big_endian")
        format = Format::Big;
      else
        fail(path, where, "unknown PLY format '" + printable(tok) + "'");
      have_format = true;
    } else if (tok == "element") {
      PlyElement e;
      std::string_view name, count;
      if (!t.next(name) || !t.next(count) || !parse_int(count, e.count) || e.count < 0) {
        fail(path, where, "malformed element line '" + printable(line) + "'");
      }
      e.name = std::string(name);
      elements.push_back(std::move(e));
    } else if (tok == "property") {
      if (elements.empty()) fail(path, where, "property before any element");
      PlyProperty p;
      t.next(tok);
      if (tok == "list") {
        p.list = true;
        std::string_view ct, it;
        if (!t.next(ct) || !t.next(it) || !ply_type(ct, p.count_type) || !ply_type(it, p.type) ||
            !ply_integral(p.count_type)) {
          fail(path, where, "malformed list property '" + printable(line) + "'");
        }
      } else if (!ply_type(tok, p.type)) {
        fail(path, where, "unknown property type '" + printable(tok) + "'");
      }
      std::string_view name;
      if (!t.next(name)) fail(path, where, "property without a name");
      p.name = std::string(name);
      elements.back().properties.push_back(std::move(p));
    } else if (tok == "end_header") {
      ended = true;
      break;
    } else if (tok != "comment" && tok != "obj_info") {
      fail(path, where, "unknown header line '" + printable(line) + "'");
    }
  }
  if (!ended) fail(path, "", "the header has no end_header line");
  if (!have_format) fail(path, "", "the header has no format line");
  const long header_lines = header.line();
  const std::size_t body = text.size() - header.remaining_bytes();

  int vertex_element = -1, face_element = -1;
  int xyz[3] = {-1, -1, -1}, indices = -1;
  for (std::size_t e = 0; e < elements.size(); ++e) {
    const auto& props = elements[e].properties;
    if (elements[e].name == "vertex") {
      vertex_element = int(e);
      for (std::size_t k = 0; k < props.size(); ++k) {
        for (int c = 0; c < 3; ++c) {
          if (!props[k].list && props[k].name == std::string(1, char('x' + c))) xyz[c] = int(k);
        }
      }
    } else if (elements[e].name == "face") {
      face_element = int(e);
      for (std::size_t k = 0; k < props.size(); ++k) {
        if (props[k].list && (props[k].name == "vertex_indices" || props[k].name == "vertex_index"))
          indices = int(k);
      }
    }
  }
  if (vertex_element < 0 || xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)
    fail(path, "header", "no vertex element with x, y, z");
  if (face_element < 0 || indices < 0) fail(path, "header", "no face element with a vertex_indices list");
  if (!ply_integral(elements[face_element].properties[indices].type)) {
    fail(path, "header", "face vertex indices have a floating-point type");
  }
  const long long nv = elements[vertex_element].count;

  // Lower bound on the body size: binary items hold their scalars and list counts; an ASCII value takes
  // at least one character and one separator (but the last value needs no separator).
  long double need = format == Format::Ascii ? -1 : 0;
  for (const auto& e : elements) {
    long double item = 0;
    for (const auto& p : e.properties)
      item += format == Format::Ascii ? 2 : ply_size(p.list ? p.count_type : p.type);
    need += item * e.count;
  }
  const std::size_t available = text.size() - body;
  if (nv > std::numeric_limits<int>::max() || need > (long double)available) {
    std::string counts;
    for (const auto& e : elements)
      counts += (counts.empty() ? "" : ", ") + std::to_string(e.count) + " " + e.name;
    fail(path, "header",
         "declares " + counts + ", which need at least " + std::to_string((unsigned long long)need) +
             " bytes, but only " + std::to_string(available) + " bytes follow the header");
  }

  SurfaceMesh mesh;
  mesh.vertices.reserve(std::size_t(nv));
  mesh.faces.reserve(std::size_t(elements[face_element].count));
  std::vector<double> values;
  std::vector<int> poly;
  // Stores item `i` of element `e` from the values gathered in `values` (a list as its count, then its
  // items). `where` is a callable so the location text is only built for a message.
  auto store = [&](std::size_t e, long long i, const auto& where) {
    if (int(e) != vertex_element && int(e) != face_element) return;
    const auto& props = elements[e].properties;
    Vec3 p = Vec3::Zero();
    std::size_t at = 0;
    for (std::size_t k = 0; k < props.size(); ++k) {
      if (int(e) == vertex_element) {
        for (int c = 0; c < 3; ++c) {
          if (xyz[c] != int(k)) continue;
          if (!std::isfinite(values[at]))
            fail(path, where(), "vertex " + std::to_string(i) + " has a non-finite coordinate");
          p[c] = values[at];
        }
      } else if (int(k) == indices) {
        const long long n = (long long)values[at];
        if (n < 3)
          fail(path, where(), "face " + std::to_string(i) + " has " + std::to_string(n) + " < 3 vertices");
        poly.clear();
        for (long long j = 0; j < n; ++j) {
          const double idx = values[at + 1 + j];
          if (idx < 0 || idx >= double(nv)) {
            fail(path, where(),
                 "face " + std::to_string(i) + " uses vertex " + std::to_string((long long)idx) +
                     ", out of range 0.." + std::to_string(nv - 1));
          }
          poly.push_back(int(idx));
        }
        add_fan(mesh.faces, poly);
      }
      at += props[k].list ? 1 + std::size_t(values[at]) : 1;
    }
    if (int(e) == vertex_element) mesh.vertices.push_back(p);
  };

  if (format == Format::Ascii) {
    LineReader lines(text, body, header_lines + 1);
    for (std::size_t e = 0; e < elements.size(); ++e) {
      const auto& el = elements[e];
      for (long long i = 0; i < el.count; ++i) {
        if (!lines.next(line, false)) {
          fail(path, at_line(lines.line()),
               "the file ends after " + std::to_string(i) + " of the " + std::to_string(el.count) + " " +
                   el.name + " items declared in the header");
        }
        const std::string where = at_line(lines.line());
        Tokens t(line);
        values.clear();
        for (const auto& p : el.properties) {
          double v = 0;
          if (!t.next(tok) || !parse_double(tok, v))
            fail(path, where,
                 el.name + " " + std::to_string(i) + ": missing or bad value for '" + p.name + "'");
          values.push_back(v);
          if (p.list) {
            if (v < 0 || v != std::floor(v) || v > (long double)line.size()) {
              fail(path, where,
                   el.name + " " + std::to_string(i) + ": bad list length '" + printable(tok) + "'");
            }
            for (long long j = 0; j < (long long)v; ++j) {
              double w = 0;
              if (!t.next(tok) || !parse_double(tok, w))
                fail(path, where, el.name + " " + std::to_string(i) + ": list '" + p.name + "' is short");
              if (ply_integral(p.type) && w != std::floor(w))
                fail(path, where,
                     el.name + " " + std::to_string(i) + ": '" + printable(tok) + "' is not an integer");
              values.push_back(w);
            }
          }
        }
        if (!t.done())
          fail(path, where, el.name + " " + std::to_string(i) + " has more values than its properties");
        store(e, i, [&] { return where; });
      }
    }
    if (lines.next(line, false)) {
      fail(path, at_line(lines.line()),
           "extra data after the elements declared in the header: '" + printable(line) + "'");
    }
  } else {
    ByteReader in(text, body, format == Format::Big);
    for (std::size_t e = 0; e < elements.size(); ++e) {
      const auto& el = elements[e];
      for (long long i = 0; i < el.count; ++i) {
        const std::size_t item_start = in.pos();
        auto where = [&] {
          return el.name + " " + std::to_string(i) + " (byte " + std::to_string(item_start) + ")";
        };
        auto truncated = [&]() {
          fail(path, where(),
               "truncated: the file ends inside " + el.name + " " + std::to_string(i) + " of the " +
                   std::to_string(el.count) + " declared");
        };
        values.clear();
        for (const auto& p : el.properties) {
          double v = 0;
          if (!in.read(p.list ? p.count_type : p.type, v)) truncated();
          values.push_back(v);
          if (p.list) {
            if (v < 0) fail(path, where(), "negative list length");
            if ((long double)v * ply_size(p.type) > (long double)(text.size() - in.pos())) truncated();
            for (long long j = 0; j < (long long)v; ++j) {
              double w = 0;
              in.read(p.type, w);
              values.push_back(w);
            }
          }
        }
        store(e, i, where);
      }
    }
    const std::string_view rest = text.substr(in.pos());
    if (rest.find_first_not_of(" \t\r\n") != std::string_view::npos) {
      fail(path, "byte " + std::to_string(in.pos()),
           std::to_string(rest.size()) + " bytes of extra data after the elements declared in the header");
    }
  }
  return mesh;
}

// ---------------------------------------------------------------------------------------------------------
// STL: a triangle soup; vertices are merged by exact position (-0 and +0 are the same position).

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

// ---------------------------------------------------------------------------------------------------------
// Writing.

void append_number(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_int(std::string& out, long long v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

template <class T>
void put_le(std::string& out, T value) {
  std::uint64_t u = 0;
  std::memcpy(&u, &value, sizeof(T));
  for (std::size_t k = 0; k < sizeof(T); ++k) out += char((u >> (8 * k)) & 0xff);
}

/// Text is built in blocks and flushed so a large mesh never needs its whole file in memory.
class BlockWriter {
 public:
  explicit BlockWriter(std::ostream& out) : out_(out) {}
  std::string& buffer() { return buf_; }
  void maybe_flush() {
    if (buf_.size() > (1u << 20)) flush();
  }
  void flush() {
    out_.write(buf_.data(), std::streamsize(buf_.size()));
    buf_.clear();
  }

 private:
  std::ostream& out_;
  std::string buf_;
};

void write_off(std::ostream& os, const SurfaceMesh& mesh) {
  BlockWriter w(os);
  std::string& s = w.buffer();
  s += "OFF\n";
  append_int(s, (long long)mesh.vertices.size());
  s += ' ';
  append_int(s, (long long)mesh.faces.size());
  s += " 0\n";
  for (const Vec3& p : mesh.vertices) {
    for (int k = 0; k < 3; ++k) {
      append_number(s, p[k]);
      s += k < 2 ? ' ' : '\n';
    }
    w.maybe_flush();
  }
  for (const Face& f : mesh.faces) {
    s += '3';
    for (int k = 0; k < 3; ++k) {
      s += ' ';
      append_int(s, f[k]);
    }
    s += '\n';
    w.maybe_flush();
  }
  w.flush();
}

void write_obj(std::ostream& os, const SurfaceMesh& mesh, const TextureCoords* uv) {
  BlockWriter w(os);
  std::string& s = w.buffer();
  s += "# written by foliate\n";
  if (uv && !uv->material_library.empty()) s += "mtllib " + uv->material_library + "\n";
  for (const Vec3& p : mesh.vertices) {
    s += 'v';
    for (int k = 0; k < 3; ++k) {
      s += ' ';
      append_number(s, p[k]);
    }
    s += '\n';
    w.maybe_flush();
  }
  const bool textured = uv && !uv->face.empty();
  if (textured) {
    for (const Eigen::Vector2d& q : uv->uv) {
      s += "vt ";
      append_number(s, q[0]);
      s += ' ';
      append_number(s, q[1]);
      s += '\n';
      w.maybe_flush();
    }
  }
  if (uv && !uv->material.empty()) s += "usemtl " + uv->material + "\n";
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    s += 'f';
    for (int k = 0; k < 3; ++k) {
      s += ' ';
      append_int(s, mesh.faces[i][k] + 1);
      if (textured) {
        s += '/';
        append_int(s, uv->face[i][k] + 1);
      }
    }
    s += '\n';
    w.maybe_flush();
  }
  w.flush();
}

void write_ply(std::ostream& os, const SurfaceMesh& mesh) {
  BlockWriter w(os);
  std::string& s = w.buffer();
  s += "ply\nformat binary_little_endian 1.0\ncomment written by foliate\nelement vertex ";
  append_int(s, (long long)mesh.vertices.size());
  s += "\nproperty double x\nproperty double y\nproperty double z\nelement face ";
  append_int(s, (long long)mesh.faces.size());
  s += "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3& p : mesh.vertices) {
    for (int k = 0; k < 3; ++k) put_le(s, p[k]);
    w.maybe_flush();
  }
  for (const Face& f : mesh.faces) {
    s += char(3);
    for (int k = 0; k < 3; ++k) put_le(s, std::int32_t(f[k]));
    w.maybe_flush();
  }
  w.flush();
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

std::string extension_of(const fs::path& path) { return lower(path.extension().string()); }

}  // namespace

SurfaceMesh read_mesh(const fs::path& path, TextureCoords* uv, const ReadOptions& options) {
  const std::string ext = extension_of(path);
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {
    throw InputUnreadable(path.string() + ": cannot be accessed: " + ec.message());
  }
  if (!fs::exists(status)) throw InputUnreadable(path.string() + ": no such file");
  if (fs::is_directory(status)) throw InputUnreadable(path.string() + ": is a folder, not a mesh file");
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl") {
    throw UsageError(path.string() + ": unknown mesh format '" + ext + "' (read: .obj .off .ply .stl)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputUnreadable(path.string() + ": cannot be opened: " + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0) throw InputUnreadable(path.string() + ": cannot determine the file size");
  if (size == 0) fail(path, "", "the file is empty");
  if (std::uint64_t(size) > options.max_file_bytes) {
    fail(path, "",
         "the file has " + std::to_string(size) + " bytes, more than the limit of " +
             std::to_string(options.max_file_bytes) + " (ReadOptions::max_file_bytes)");
  }
  std::string data(std::size_t(size), '\0');
  in.read(data.data(), size);
  if (in.gcount() != size)
    throw IoError(path.string() + ": reading failed after " + std::to_string(in.gcount()) + " bytes");

  if (uv) *uv = TextureCoords{};
  SurfaceMesh mesh = ext == ".off"   ? read_off(path, data)
                     : ext == ".obj" ? read_obj(path, data, uv)
                     : ext == ".ply" ? read_ply(path, data)
                                     : read_stl(path, data);
  if (mesh.faces.empty()) fail(path, "", "contains no faces");
  return mesh;
}

void write_mesh(const fs::path& path, const SurfaceMesh& mesh, const TextureCoords* uv) {
  const std::string ext = extension_of(path);
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl") {
    throw UsageError(path.string() + ": unknown mesh format '" + ext + "' (write: .obj .off .ply .stl)");
  }
  if (uv && !uv->face.empty() && uv->face.size() != mesh.faces.size()) {
    throw UsageError(path.string() + ": texture coordinates have " + std::to_string(uv->face.size()) +
                     " faces but the mesh has " + std::to_string(mesh.faces.size()));
  }
  write_file_atomically(path, [&](std::ostream& os) {
    if (ext == ".off")
      write_off(os, mesh);
    else if (ext == ".obj")
      write_obj(os, mesh, uv);
    else if (ext == ".ply")
      write_ply(os, mesh);
    else
      write_stl(os, mesh);
  });
}

}  // namespace foliate
