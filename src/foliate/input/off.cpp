// OFF: [C][N][ST]OFF header (or none), "V F E", V vertex lines (first 3 numbers used), F face lines
// "n i1 .. in [colour]". One item per line, as every writer we know does.
#include <algorithm>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "foliate/input/detail/formats.hpp"
#include "foliate/input/detail/text.hpp"

namespace foliate::detail {

namespace fs = std::filesystem;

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
             " faces, which need at least " + byte_count(need) + " bytes, but only " +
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

}  // namespace foliate::detail
