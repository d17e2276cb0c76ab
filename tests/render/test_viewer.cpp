// The viewer page carries its data losslessly enough to draw (Float32 positions, exact indices), keeps
// the title from breaking out of its <script> element, and needs no file beside it.
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/render/viewer.hpp"
#include "test_support.hpp"

using namespace foliate;

namespace {

std::string base64_decode(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  // Unsigned: the buffer keeps every sextet read and overflows after five; only its low bits are ever read,
  // and an unsigned shift drops the high ones where a signed one is undefined.
  int bits = 0;
  std::uint32_t buffer = 0;
  for (char c : text) {
    const int v = value(c);
    if (v < 0) break;  // '=' padding
    buffer = (buffer << 6) | std::uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((buffer >> bits) & 0xff);
    }
  }
  return out;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("the viewer embeds three.js and every leaf, and escapes the title", "[render]") {
  RenderInput in;
  in.input = make_ellipsoid(Vec3(1.0, 0.8, 0.6), 2, Vec3(3, 4, 5));
  in.injection_point = Vec3(3.1, 4.0, 5.0);
  in.title = "</script><script>alert(1)</script> & \"quotes\"";
  for (int i = 0; i < 3; ++i) {
    in.leaves.push_back(make_ellipsoid(Vec3(1.0, 0.8, 0.6) * (1.0 - 0.3 * i), 1 + i, Vec3(3, 4, 5)));
    in.parameters.push_back(0.5 * i);
  }
  const auto html = test::scratch_dir("render_viewer") / "viewer.html";
  write_viewer_html(html, in);
  const std::string page = test::read_file(html);

  // Only the page's own three scripts (import map, data, start-up module) open and close.
  CHECK(count(page, "<script") == 3);
  CHECK(count(page, "</script>") == 3);
  CHECK(count(page, "alert(1)") == 3);  // the title, escaped, in <title>, <h1> and the data
  // Nothing is loaded from outside the file: every module is a data: URL of the import map.
  CHECK(page.find("src=") == std::string::npos);
  CHECK(page.find("http://") == std::string::npos);
  CHECK(page.find("https://") == std::string::npos);
  const std::string map_begin = "<script type=\"importmap\">";
  const std::size_t m0 = page.find(map_begin) + map_begin.size();
  const auto imports = nlohmann::json::parse(page.substr(m0, page.find("</script>", m0) - m0)).at("imports");
  for (const char* name : {"three", "three/addons/controls/OrbitControls.js", "foliate-viewer"}) {
    const std::string url = imports.at(name).get<std::string>();
    REQUIRE(url.rfind("data:text/javascript;base64,", 0) == 0);
    const std::string source = base64_decode(url.substr(url.find(',') + 1));
    CHECK(source.size() > 1000);
    if (std::string(name) == "three") CHECK(source.find("REVISION") != std::string::npos);
  }

  const std::string data_begin = "<script type=\"application/json\" id=\"foliate-data\">";
  const std::size_t d0 = page.find(data_begin) + data_begin.size();
  const auto data = nlohmann::json::parse(page.substr(d0, page.find("</script>", d0) - d0));
  CHECK(data.at("title").get<std::string>() == in.title);
  const Vec3 centre(data.at("centre")[0], data.at("centre")[1], data.at("centre")[2]);
  // Round-off.
  CHECK(centre.isApprox(Vec3(3, 4, 5), 1e-12));
  REQUIRE(data.at("leaves").size() == in.leaves.size());
  for (std::size_t i = 0; i < in.leaves.size(); ++i) {
    INFO("leaf " << i);
    const auto& leaf = data.at("leaves")[i];
    CHECK(leaf.at("parameter").get<double>() == in.parameters[i]);
    const std::string positions = base64_decode(leaf.at("positions"));
    const std::string indices = base64_decode(leaf.at("indices"));
    REQUIRE(positions.size() == 12 * in.leaves[i].vertices.size());
    REQUIRE(indices.size() == 12 * in.leaves[i].faces.size());
    for (std::size_t v = 0; v < in.leaves[i].vertices.size(); ++v)
      for (int k = 0; k < 3; ++k) {
        float f;
        std::memcpy(&f, positions.data() + 12 * v + 4 * k, 4);
        // Float storage of the viewer's positions (6e-8 relative).
        REQUIRE(std::abs(f + centre[k] - in.leaves[i].vertices[v][k]) < 1e-6);
      }
    for (std::size_t f = 0; f < in.leaves[i].faces.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        std::uint32_t idx;
        std::memcpy(&idx, indices.data() + 12 * f + 4 * k, 4);
        REQUIRE(static_cast<int>(idx) == in.leaves[i].faces[f][k]);
      }
  }
  CHECK(!data.at("input").is_null());
}

TEST_CASE("the viewer refuses invalid input", "[render]") {
  RenderInput in;
  in.leaves.push_back(make_sphere(1.0, 1));
  in.parameters.push_back(std::nan(""));
  const auto dir = test::scratch_dir("render_viewer_bad");
  CHECK_THROWS_AS(write_viewer_html(dir / "viewer.html", in), UsageError);
  CHECK(std::filesystem::is_empty(dir));
}
