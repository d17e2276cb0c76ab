// The ParaView series: leaves.pvd is well-formed XML naming every leaf file with its index as timestep,
// and each .vtp holds exactly the leaf's points and triangles.
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "foliate/core/errors.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/render/paraview.hpp"
#include "test_support.hpp"

using namespace foliate;

namespace {

/// Element tags open and close in order (a small well-formedness check: no XML library needed).
bool tags_balance(const std::string& xml) {
  std::vector<std::string> open;
  const std::regex tag(R"(<(/?)([A-Za-z_][\w.-]*)[^>]*?(/?)>)");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), tag); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    if (m[3] == "/") continue;
    if (m[1] == "/") {
      if (open.empty() || open.back() != m[2]) return false;
      open.pop_back();
    } else {
      open.push_back(m[2]);
    }
  }
  return open.empty();
}

std::string attribute(const std::string& xml, const std::string& name) {
  std::smatch m;
  REQUIRE(std::regex_search(xml, m, std::regex(name + "=\"([^\"]*)\"")));
  return m[1];
}

/// Where the raw appended data of a VTK XML file starts: after the "_" that opens it.
std::size_t appended_base(const std::string& xml) {
  const std::size_t section = xml.find("<AppendedData encoding=\"raw\">");
  REQUIRE(section != std::string::npos);
  const std::size_t underscore = xml.find('_', section);
  REQUIRE(underscore != std::string::npos);
  return underscore + 1;
}

/// The XML of a file without its raw appended bytes (which may hold '<' and '>'), closing tags kept.
std::string xml_text(const std::string& xml) {
  if (xml.find("<AppendedData") == std::string::npos) return xml;
  const std::size_t close = xml.rfind("</AppendedData>");
  REQUIRE(close != std::string::npos);
  return xml.substr(0, appended_base(xml)) + xml.substr(close);
}

/// The values of the DataArray named `name`: inline ASCII, or raw appended (a UInt64 byte count, then the
/// values in little-endian order, Float64 or Int32) at its offset from the appended data's start.
std::vector<double> data_array(const std::string& xml, const std::string& name) {
  const std::size_t at = xml.find("Name=\"" + name + "\"");
  REQUIRE(at != std::string::npos);
  const std::size_t tag_begin = xml.rfind('<', at), tag_end = xml.find('>', at);
  const std::string tag = xml.substr(tag_begin, tag_end - tag_begin + 1);
  std::vector<double> out;
  if (tag.find("format=\"appended\"") == std::string::npos) {
    const std::size_t end = xml.find("</DataArray>", at);
    std::istringstream in(xml.substr(tag_end + 1, end - tag_end - 1));
    for (double x; in >> x;) out.push_back(x);
    return out;
  }
  const std::size_t start = appended_base(xml) + std::stoul(attribute(tag, "offset"));
  std::uint64_t bytes = 0;
  REQUIRE(start + sizeof bytes <= xml.size());
  std::memcpy(&bytes, xml.data() + start, sizeof bytes);
  REQUIRE(start + sizeof bytes + bytes <= xml.size());
  const char* p = xml.data() + start + sizeof bytes;
  const std::string type = attribute(tag, "type");
  if (type == "Float64") {
    out.resize(bytes / sizeof(double));
    std::memcpy(out.data(), p, bytes);
  } else {
    REQUIRE(type == "Int32");
    std::vector<std::int32_t> v(bytes / sizeof(std::int32_t));
    std::memcpy(v.data(), p, bytes);
    out.assign(v.begin(), v.end());
  }
  return out;
}

}  // namespace

TEST_CASE("the ParaView series names every leaf and each .vtp holds the leaf", "[render]") {
  RenderInput in;
  in.input = make_ellipsoid(Vec3(1.0, 0.8, 0.6), 3);
  const std::vector<int> subdivisions = {3, 2, 1};
  for (std::size_t i = 0; i < subdivisions.size(); ++i) {
    in.leaves.push_back(
        make_ellipsoid(Vec3(1.0, 0.8, 0.6) * (0.9 - 0.3 * i), subdivisions[i], Vec3(0.01, 0.02, 0.03)));
    in.parameters.push_back(0.5 * i);
  }
  const auto dir = test::scratch_dir("render_paraview") / "series";  // created by the writer
  write_paraview_series(dir, in);

  const std::string pvd = test::read_file(dir / "leaves.pvd");
  CHECK(tags_balance(pvd));
  CHECK(attribute(pvd, "type") == "Collection");
  const std::regex dataset(R"re(<DataSet\s+timestep="(\d+)"[^>]*file="([^"]+)")re");
  std::vector<std::pair<int, std::string>> entries;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), dataset); it != std::sregex_iterator(); ++it)
    entries.emplace_back(std::stoi((*it)[1]), (*it)[2]);
  REQUIRE(entries.size() == in.leaves.size());

  for (std::size_t i = 0; i < entries.size(); ++i) {
    INFO("leaf " << i);
    CHECK(entries[i].first == static_cast<int>(i));
    const SurfaceMesh& leaf = in.leaves[i];
    const std::string vtp = test::read_file(dir / entries[i].second);
    CHECK(tags_balance(xml_text(vtp)));
    CHECK(attribute(vtp, "byte_order") == "LittleEndian");
    CHECK(attribute(vtp, "type") == "PolyData");
    CHECK(std::stoul(attribute(vtp, "NumberOfPoints")) == leaf.vertices.size());
    CHECK(std::stoul(attribute(vtp, "NumberOfPolys")) == leaf.faces.size());
    const std::vector<double> points = data_array(vtp, "Points");
    REQUIRE(points.size() == 3 * leaf.vertices.size());
    for (std::size_t v = 0; v < leaf.vertices.size(); ++v)
      for (int k = 0; k < 3; ++k) REQUIRE(points[3 * v + k] == leaf.vertices[v][k]);  // exact round trip
    const std::vector<double> connectivity = data_array(vtp, "connectivity");
    REQUIRE(connectivity.size() == 3 * leaf.faces.size());
    for (std::size_t f = 0; f < leaf.faces.size(); ++f)
      for (int k = 0; k < 3; ++k) REQUIRE(connectivity[3 * f + k] == leaf.faces[f][k]);
    const std::vector<double> offsets = data_array(vtp, "offsets");
    REQUIRE(offsets.size() == leaf.faces.size());
    CHECK(offsets.back() == 3.0 * leaf.faces.size());
    const std::vector<double> parameter = data_array(vtp, "parameter");
    REQUIRE(parameter.size() == leaf.vertices.size());
    CHECK(parameter.front() == in.parameters[i]);
    CHECK(data_array(vtp, "leaf_index") == std::vector<double>{static_cast<double>(i)});
  }
  const std::string input = test::read_file(dir / "input.vtp");
  CHECK(tags_balance(xml_text(input)));
  CHECK(data_array(input, "Points").size() == 3 * in.input.vertices.size());
  CHECK(std::stoul(attribute(input, "NumberOfPoints")) == in.input.vertices.size());
}

TEST_CASE("the ParaView series refuses mismatched parameters before writing", "[render]") {
  RenderInput in;
  in.leaves.push_back(make_sphere(1.0, 1));
  const auto dir = test::scratch_dir("render_paraview_bad");
  CHECK_THROWS_AS(write_paraview_series(dir / "series", in), UsageError);
  CHECK(!std::filesystem::exists(dir / "series"));
}
