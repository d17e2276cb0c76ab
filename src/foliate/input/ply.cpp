// PLY: ASCII or binary (either endianness). Elements "vertex" (x, y, z) and "face" (list vertex_indices or
// vertex_index); every other element and property is read past.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "foliate/input/detail/binary.hpp"
#include "foliate/input/detail/formats.hpp"
#include "foliate/input/detail/text.hpp"

namespace foliate::detail {

namespace fs = std::filesystem;

namespace {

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

}  // namespace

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
      // A second vertex or face element would leave it open which one the mesh comes from.
      for (const PlyElement& seen : elements) {
        if ((e.name == "vertex" || e.name == "face") && seen.name == e.name)
          fail(path, where, "a second '" + e.name + "' element");
      }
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
         "declares " + counts + ", which need at least " + byte_count(need) +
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
                 "face " + std::to_string(i) + " uses vertex " + number_text(idx) +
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
      // Items without properties hold no bytes, so the size check above cannot bound their count: looping
      // over them would spin on a header that declares 9e18 of them.
      if (el.properties.empty()) continue;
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

}  // namespace foliate::detail
