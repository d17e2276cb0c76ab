// OBJ: v, vt, f (v, v/vt, v//vn, v/vt/vn; negative = relative to the items read so far), mtllib, usemtl.
// Other statements (vn, o, g, s, l, p, ...) carry nothing the foliation uses and are skipped.
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "foliate/input/detail/formats.hpp"
#include "foliate/input/detail/text.hpp"

namespace foliate::detail {

namespace fs = std::filesystem;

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
            if (idx < -count) {  // not -idx > count: -LLONG_MIN overflows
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

}  // namespace foliate::detail
