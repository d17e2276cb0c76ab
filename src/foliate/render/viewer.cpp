#include "foliate/render/viewer.hpp"

#include <cstdint>
#include <cstdio>
#include <sstream>

#include "foliate/core/atomic_file.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/core/little_endian.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/render/detail/base64.hpp"
#include "foliate/render/detail/viewer_assets.hpp"

namespace foliate {
namespace {

/// {"positions": base64 Float32 xyz relative to `centre`, "indices": base64 Uint32 triangles}
std::string mesh_json(const SurfaceMesh& mesh, const Vec3& centre) {
  std::string positions, indices;
  positions.reserve(mesh.vertices.size() * 12);
  for (const Vec3& p : mesh.vertices) {
    for (int k = 0; k < 3; ++k) put_le(positions, static_cast<float>(p[k] - centre[k]));
  }
  indices.reserve(mesh.faces.size() * 12);
  for (const Face& f : mesh.faces)
    for (int i : f) put_le(indices, static_cast<std::uint32_t>(i));
  return "{\"positions\":\"" + detail::base64_encode(positions.data(), positions.size()) +
         "\",\"indices\":\"" + detail::base64_encode(indices.data(), indices.size()) + "\"}";
}

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string vec_json(const Vec3& v) {
  return "[" + number(v.x()) + "," + number(v.y()) + "," + number(v.z()) + "]";
}

/// A JSON string that is also safe inside an HTML <script> element: '<', '>' and '&' become \u escapes.
std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == '<' || c == '>' || c == '&') {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// A JavaScript module as a data: URL, so the import map resolves it without any file or network access
/// (a page opened from disk may not import other files).
std::string module_url(std::string_view source) {
  return "data:text/javascript;base64," + detail::base64_encode(source.data(), source.size());
}

void replace_all(std::string& text, const std::string& key, const std::string& value) {
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size()))
    text.replace(at, key.size(), value);
}

}  // namespace

void write_viewer_html(const std::filesystem::path& html, const RenderInput& in) {
  validate_render_input(in);
  BoundingBox box = bounding_box(in.input);
  for (const SurfaceMesh& leaf : in.leaves) {
    const BoundingBox b = bounding_box(leaf);
    box.min = box.min.cwiseMin(b.min);
    box.max = box.max.cwiseMax(b.max);
  }
  if (!(box.min.array() <= box.max.array()).all()) box.min = box.max = in.injection_point;
  const Vec3 centre = 0.5 * (box.min + box.max);

  std::ostringstream data;
  data << "{\"title\":" << json_string(in.title) << ",\"threeVersion\":\"" << FOLIATE_THREE_VERSION << "\""
       << ",\"centre\":" << vec_json(centre) << ",\"boxMin\":" << vec_json(box.min)
       << ",\"boxMax\":" << vec_json(box.max) << ",\"injection\":" << vec_json(in.injection_point)
       << ",\"input\":";
  data << (in.input.empty() ? std::string("null") : mesh_json(in.input, centre));
  data << ",\"leaves\":[";
  for (std::size_t i = 0; i < in.leaves.size(); ++i) {
    const std::string mesh = mesh_json(in.leaves[i], centre);
    data << (i ? "," : "") << "{\"parameter\":" << number(in.parameters[i]) << "," << mesh.substr(1);
  }
  data << "]}";

  const std::string import_map = "{\"imports\":{\"three\":\"" + module_url(detail::asset_three_module()) +
                                 "\",\"three/addons/controls/OrbitControls.js\":\"" +
                                 module_url(detail::asset_orbit_controls()) + "\",\"foliate-viewer\":\"" +
                                 module_url(detail::asset_viewer_module()) + "\"}}";
  std::string page(detail::asset_viewer_page());
  replace_all(page, "<!--FOLIATE_IMPORTMAP-->", import_map);
  replace_all(page, "<!--FOLIATE_DATA-->", data.str());
  replace_all(page, "<!--FOLIATE_TITLE-->", html_escape(in.title.empty() ? "foliation" : in.title));
  write_file_atomically(
      html, [&](std::ostream& out) { out.write(page.data(), static_cast<std::streamsize>(page.size())); });
}

}  // namespace foliate
