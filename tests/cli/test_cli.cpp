// The command-line contract of docs/cli.md, checked on the built `foliate` binary run as a user runs it: exit
// codes provoked by real causes, the run folder after failures and interrupts, --force, inspect's JSON, render's
// PNG, and --help against the documentation.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "foliate/core/sha256.hpp"
#include "foliate/input/io.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"
#include "run_tool.hpp"
#include "test_support.hpp"

using namespace foliate;
using namespace foliate::test;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A small run of the level set as docs/cli.md's users would start one: a coarse grid, few steps, and a
// sphericity no run reaches, so that the step cap (not convergence at step 0 of a near-sphere) ends the run.
const std::vector<std::string> kQuickLevelSet = {"--backend", "levelset", "--ls-resolution", "32",
                                                 "--ls-original-resolution", "32", "--leaves", "3",
                                                 "--max-steps", "3", "--sphericity", "1e-9"};
// The smallest run, for the cases where only the folder matters: one step on the coarsest grid allowed, from a
// given point (no search for the default one) of small_sphere().
const std::vector<std::string> kTinyLevelSet = {"--backend", "levelset", "--ls-resolution", "16",
                                                "--ls-original-resolution", "16", "--leaves", "2",
                                                "--max-steps", "1", "--sphericity", "1e-9", "--injection", "0,0,0",
                                                "--no-pictures"};

/// A sphere of radius 0.5 about the origin with 1280 faces, as OFF in `dir`.
fs::path small_sphere(const fs::path& dir) {
  const fs::path path = dir / "small_sphere.off";
  write_mesh(path, make_sphere(0.5, 3));
  return path;
}

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

json parse_json_file(const fs::path& path) {
  INFO(path.string());
  REQUIRE(fs::is_regular_file(path));
  json j;
  REQUIRE_NOTHROW(j = json::parse(read_file(path)));
  return j;
}

/// Names in `dir` that look like a leftover of an atomic write of `target` (its staging or old copy).
std::vector<std::string> leftovers_beside(const fs::path& target) {
  std::vector<std::string> found;
  const std::string name = target.filename().string();
  for (const auto& e : fs::directory_iterator(target.parent_path())) {
    const std::string n = e.path().filename().string();
    if (n != name && n.find(name) != std::string::npos) found.push_back(n);
  }
  return found;
}

/// True when every edge of the mesh is used exactly once in each direction (closed, consistently oriented).
bool closed_and_oriented(const SurfaceMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : m.faces) {
    for (int e = 0; e < 3; ++e) ++directed[{int(f[e]), int(f[(e + 1) % 3])}];
  }
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    const auto twin = directed.find({edge.second, edge.first});
    if (twin == directed.end() || twin->second != 1) return false;
  }
  return !m.faces.empty();
}

bool has_png_signature(const fs::path& path) {
  if (!fs::is_regular_file(path)) return false;
  const std::string bytes = read_file(path);
  return bytes.size() > 8 && bytes.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) == 0;
}

/// The folder a run leaves after exiting early or normally: report.json parses, names leaves 0.. in order, each
/// leaf file is there and is a closed, consistently oriented mesh. Returns the report.
json check_run_folder(const fs::path& dir, const std::string& ext) {
  INFO("run folder " << dir.string());
  REQUIRE(fs::is_directory(dir));
  const json report = parse_json_file(dir / "report.json");
  REQUIRE(report.at("schema") == 1);
  REQUIRE(report.at("leaves").is_array());
  REQUIRE(!report.at("leaves").empty());
  int k = 0;
  for (const json& leaf : report.at("leaves")) {
    REQUIRE(leaf.at("index") == k);
    const fs::path file = dir / leaf.at("file").get<std::string>();
    INFO("leaf " << k << ": " << file.string());
    REQUIRE(file.extension() == ext);
    REQUIRE(fs::is_regular_file(file));
    const SurfaceMesh mesh = read_mesh(file);
    REQUIRE(int(mesh.faces.size()) == leaf.at("faces").get<int>());
    REQUIRE(closed_and_oriented(mesh));
    ++k;
  }
  REQUIRE(leftovers_beside(dir).empty());
  return report;
}

/// The open box: the cube [-0.5, 0.5]^3 with its top two triangles missing, as OFF text.
fs::path write_open_box(const fs::path& dir) {
  SurfaceMesh cube = make_cube(0.5);
  cube.faces.erase(cube.faces.begin() + 2, cube.faces.begin() + 4);  // the +z face (corners 4 5 7 6)
  const fs::path path = dir / "open_box.off";
  std::ofstream out(path);
  out << "OFF\n" << cube.vertices.size() << " " << cube.faces.size() << " 0\n";
  for (const Vec3& v : cube.vertices) out << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& f : cube.faces) out << "3 " << f[0] << " " << f[1] << " " << f[2] << "\n";
  return path;
}

/// A finished small level-set run of builtin:sphere, made once and shared by the cases that only read it.
const fs::path& finished_run() {
  static const fs::path dir = [] {
    const fs::path root = scratch_dir("cli_finished_run");
    const fs::path out = root / "run";
    const ToolResult r = run_tool(cat({"run", "builtin:sphere", "--out", out.string()}, kQuickLevelSet), root / "io");
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    return out;
  }();
  return dir;
}

/// Long flags in the option column of a CLI11 --help text (the lines that start with "-").
std::set<std::string> help_flags(const std::string& help) {
  std::set<std::string> flags;
  std::istringstream in(help);
  std::string line;
  const std::regex flag("--[a-z0-9][a-z0-9-]*");
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] != '-') continue;
    const std::string names = line.substr(first, line.find(' ', first) - first);  // "-q,--quiet" or "--leaves"
    for (std::sregex_iterator it(names.begin(), names.end(), flag), end; it != end; ++it) flags.insert(it->str());
  }
  return flags;
}

/// The option-column text of `flag` in a --help text ("--leaves INT [10]"), empty when absent.
std::string help_line(const std::string& help, const std::string& flag) {
  std::istringstream in(help);
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] != '-') continue;
    const std::string names = line.substr(first, line.find(' ', first) - first);
    std::regex own("(^|,)" + flag + "($|[,{])");
    if (std::regex_search(names, own)) return line.substr(first);
  }
  return {};
}

/// The default CLI11 prints for `flag` ("--leaves INT=10": "10"; "--fem-surgery ENUM:... OR {1,0,2}=sdf": "sdf"),
/// or empty: the text after the first '=' of the option column, which ends at the first double space.
std::string help_default(const std::string& help, const std::string& flag) {
  const std::string line = help_line(help, flag);
  const std::string column = line.substr(0, line.find("  "));
  const auto eq = column.find('=');
  if (eq == std::string::npos) return {};
  const std::string rest = column.substr(eq + 1);
  return rest.substr(0, rest.find(' '));
}

std::string docs_cli() { return read_file(fs::path(FOLIATE_SOURCE_DIR) / "docs" / "cli.md"); }

/// The lines of the section of docs/cli.md whose heading starts with `heading`.
std::vector<std::string> doc_section(const std::string& heading) {
  std::istringstream in(docs_cli());
  std::vector<std::string> lines;
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) inside = line.rfind(heading, 0) == 0;
    else if (inside) lines.push_back(line);
  }
  return lines;
}

/// Cells of a Markdown table row (split at unescaped '|').
std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::string cell;
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (row[i] == '\\' && i + 1 < row.size() && row[i + 1] == '|') {
      cell += '|';
      ++i;
    } else if (row[i] == '|') {
      out.push_back(cell);
      cell.clear();
    } else {
      cell += row[i];
    }
  }
  if (!out.empty()) out.erase(out.begin());  // before the first '|'
  for (std::string& c : out) {
    c.erase(0, c.find_first_not_of(' '));
    c.erase(c.find_last_not_of(' ') + 1);
  }
  return out;
}

std::set<std::string> flags_in(const std::string& text) {
  std::set<std::string> flags;
  const std::regex flag("--[a-z0-9][a-z0-9*-]*");
  for (std::sregex_iterator it(text.begin(), text.end(), flag), end; it != end; ++it) flags.insert(it->str());
  return flags;
}

/// The flags named in the first cell of the Commands table's row of `command`.
std::set<std::string> documented_command_flags(const std::string& command) {
  for (const std::string& line : doc_section("## Commands")) {
    if (line.rfind("| `" + command + " ", 0) == 0 || line.rfind("| `" + command + "`", 0) == 0) {
      return flags_in(cells(line).at(0));
    }
  }
  FAIL("docs/cli.md has no row for " << command << " in its Commands table");
  return {};
}

struct OptionRow {
  std::set<std::string> flags;
  std::string default_value;
};

/// The rows of docs/cli.md's "Options of run" table.
std::vector<OptionRow> documented_run_options() {
  std::vector<OptionRow> rows;
  for (const std::string& line : doc_section("## Options of `run`")) {
    if (line.rfind("| `", 0) != 0) continue;
    const std::vector<std::string> c = cells(line);
    REQUIRE(c.size() >= 3);
    OptionRow row{flags_in(c[0]), c[1]};
    row.default_value.erase(std::remove(row.default_value.begin(), row.default_value.end(), '`'), row.default_value.end());
    rows.push_back(row);
  }
  return rows;
}

bool is_backend_flag(const std::string& f) { return f.rfind("--fem-", 0) == 0 || f.rfind("--ls-", 0) == 0; }

bool parse_number(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}

Vec3 vec(const json& j) {
  REQUIRE(j.is_array());
  REQUIRE(j.size() == 3);
  return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

}  // namespace

// ---------------------------------------------------------------------------------------------------- --help

TEST_CASE("run --help and the Options of run table of docs/cli.md name the same flags with the same defaults", "[cli][help]") {
  const fs::path io = scratch_dir("cli_help_run");
  const ToolResult r = run_tool({"run", "--help"}, io);
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  const std::set<std::string> help = help_flags(r.out);
  REQUIRE(help.count("--out") == 1);  // the parser of the help text works

  // Every long flag of run --help is in docs/cli.md (backend flags: docs/fem.md and docs/levelset.md).
  const std::set<std::string> doc_all = flags_in(docs_cli());
  for (const std::string& f : help) {
    if (is_backend_flag(f)) continue;
    INFO("run --help prints " << f);
    CHECK(doc_all.count(f) == 1);
  }

  // Every flag the table names is in run --help, and where both give a default they agree.
  const std::vector<OptionRow> rows = documented_run_options();
  REQUIRE(rows.size() >= 20);
  int defaults_compared = 0;
  for (const OptionRow& row : rows) {
    for (const std::string& f : row.flags) {
      if (f.find('*') != std::string::npos) continue;  // --fem-*, --ls-*: the backend docs' tables
      INFO("docs/cli.md documents " << f << " (default '" << row.default_value << "')");
      CHECK(help.count(f) == 1);
      if (row.flags.size() != 1 || help.count(f) == 0) continue;
      const std::string shown = help_default(r.out, f);
      double doc_value = 0, help_value = 0;
      if (parse_number(row.default_value, doc_value)) {
        INFO("run --help: " << help_line(r.out, f));
        REQUIRE(parse_number(shown, help_value));
        CHECK(help_value == Approx(doc_value).epsilon(1e-4));
        ++defaults_compared;
      } else if (row.default_value == "required") {
        INFO("run --help: " << help_line(r.out, f));
        CHECK(help_line(r.out, f).find("REQUIRED") != std::string::npos);
      } else if (!row.default_value.empty() && row.default_value.find(' ') == std::string::npos &&
                 row.default_value != "off") {
        INFO("run --help: " << help_line(r.out, f));
        CHECK(shown == row.default_value);
        ++defaults_compared;
      }
    }
  }
  CHECK(defaults_compared >= 15);
}

TEST_CASE("inspect, compare, map and render --help exit 0 and name the options docs/cli.md gives them", "[cli][help]") {
  const fs::path io = scratch_dir("cli_help_commands");
  std::map<std::string, std::string> help;
  for (const std::string command : {"inspect", "run", "compare", "map", "render", "batch"}) {
    const ToolResult r = run_tool({command, "--help"}, io);
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE(r.out.find(command) != std::string::npos);
    help[command] = r.out;
  }

  // foliate --help names every command of the Commands table; --version says which build.
  {
    const ToolResult r = run_tool({"--help"}, io);
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    int commands = 0;
    for (const std::string& line : doc_section("## Commands")) {
      std::smatch m;
      if (!std::regex_search(line, m, std::regex("^\\| `([a-z]+)[ `]"))) continue;
      INFO("docs/cli.md command " << m[1]);
      CHECK(std::regex_search(r.out, std::regex("\\n +" + m[1].str() + " ")));
      ++commands;
    }
    CHECK(commands == 6);
    // The exit codes it lists are those of the table.
    std::set<int> documented, listed;
    for (const std::string& line : doc_section("## Exit codes")) {
      std::smatch m;
      if (std::regex_search(line, m, std::regex("^\\| ([0-9]+) \\|"))) documented.insert(std::stoi(m[1]));
    }
    const auto from = r.out.find("Exit codes:"), to = r.out.find("Usage:");
    REQUIRE(from != std::string::npos);
    REQUIRE(to > from);
    const std::string codes = r.out.substr(from, to - from);
    const std::regex number("\\b([0-9]+) [a-zA-Z]");
    for (std::sregex_iterator it(codes.begin(), codes.end(), number), end; it != end; ++it) {
      listed.insert(std::stoi((*it)[1]));
    }
    CHECK(documented.size() == 9);
    CHECK(listed == documented);
    const ToolResult v = run_tool({"--version"}, io);
    INFO(v.describe());
    CHECK(v.exit_code == 0);
    CHECK(v.out.rfind("foliate ", 0) == 0);
  }

  // inspect: its row in the Commands table lists every option it has.
  {
    std::set<std::string> shown = help_flags(help["inspect"]);
    shown.erase("--help");
    CHECK(shown == documented_command_flags("inspect"));
  }
  // render: every option its row lists is there.
  const std::set<std::string> render = help_flags(help["render"]);
  const std::set<std::string> render_doc = documented_command_flags("render");
  REQUIRE(render_doc.size() >= 4);
  for (const std::string& f : render_doc) {
    INFO("docs/cli.md: render " << f);
    CHECK(render.count(f) == 1);
  }

  // batch: run's options but INPUT, --out, --force, --resume, --no-checkpoint, -q and -v, plus its own, which its
  // table in docs/cli.md lists.
  {
    std::set<std::string> expected = help_flags(help["run"]);
    for (const char* f : {"--force", "--resume", "--no-checkpoint", "--verbose"}) expected.erase(f);
    std::set<std::string> own;
    for (const std::string& line : doc_section("## Options of `batch`")) {
      if (line.rfind("| `", 0) == 0) {
        const std::set<std::string> f = flags_in(cells(line).at(0));
        own.insert(f.begin(), f.end());
      }
    }
    CHECK(own == std::set<std::string>({"--out", "--jobs", "--threads", "--quiet"}));
    expected.insert(own.begin(), own.end());
    CHECK(help_flags(help["batch"]) == expected);
  }

  // compare and map "share the flow and backend options" of run: the same --fem-* / --ls-* flags, and the flow
  // options of the table, plus --out.
  const std::set<std::string> run = help_flags(help["run"]);
  std::set<std::string> run_backend;
  for (const std::string& f : run) {
    if (is_backend_flag(f)) run_backend.insert(f);
  }
  REQUIRE(run_backend.size() >= 20);
  std::set<std::string> documented;
  for (const OptionRow& row : documented_run_options()) documented.insert(row.flags.begin(), row.flags.end());
  const std::vector<std::string> flow = {"--dtau", "--alpha", "--sphericity", "--max-steps", "--time-budget",
                                         "--margin", "--no-self-intersection-check", "--no-flatten-folds"};
  for (const std::string command : {"compare", "map"}) {
    const std::set<std::string> shown = help_flags(help[command]);
    std::set<std::string> backend;
    for (const std::string& f : shown) {
      if (is_backend_flag(f)) backend.insert(f);
    }
    INFO(command);
    CHECK(backend == run_backend);
    CHECK(shown.count("--out") == 1);
    for (const std::string& f : flow) {
      INFO(f);
      REQUIRE(documented.count(f) == 1);  // the list above is the table's
      CHECK(shown.count(f) == 1);
    }
  }
}

TEST_CASE("render --help prints no option that docs/cli.md does not list for render", "[cli][help]") {
  // Known mismatch: render has --line-width (apps/foliate/cmd_render.cpp), its row in docs/cli.md does not.
  const fs::path io = scratch_dir("cli_help_render");
  const ToolResult r = run_tool({"render", "--help"}, io);
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  std::set<std::string> shown = help_flags(r.out);
  shown.erase("--help");
  REQUIRE(!shown.empty());
  CHECK(shown == documented_command_flags("render"));
}

// ---------------------------------------------------------------------------------------------------- inspect

TEST_CASE("inspect builtin:sphere prints the documented JSON fields with values that fit a sphere", "[cli][inspect]") {
  const fs::path io = scratch_dir("cli_inspect_sphere");
  const ToolResult r = run_tool({"inspect", "builtin:sphere"}, io);
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  json j;
  REQUIRE_NOTHROW(j = json::parse(r.out));  // stdout is the JSON and nothing else

  REQUIRE(j.at("input") == "builtin:sphere");
  REQUIRE(j.at("valid") == true);
  REQUIRE(j.at("repairs").is_array());
  REQUIRE(j.at("warnings").is_array());
  const int v = j.at("vertices").get<int>(), f = j.at("faces").get<int>();
  REQUIRE(v > 100);
  REQUIRE(f == 2 * v - 4);  // Euler: a closed genus-0 triangle mesh
  REQUIRE(j.at("components") == 1);
  REQUIRE(j.at("genus") == 0);
  const double volume = j.at("volume").get<double>(), area = j.at("area").get<double>();
  REQUIRE(volume > 0);
  REQUIRE(area > 0);
  // A sphere is the isoperimetric optimum: 36 pi V^2 <= A^3, with near equality for a fine sphere.
  const double iso = 36 * M_PI * volume * volume / (area * area * area);
  REQUIRE(iso <= 1.0 + 1e-9);
  REQUIRE(iso > 0.97);

  const Vec3 lo = vec(j.at("bounding_box").at("min")), hi = vec(j.at("bounding_box").at("max"));
  REQUIRE((hi - lo).minCoeff() > 0);
  REQUIRE(j.at("bounding_box").at("diagonal").get<double>() == Approx((hi - lo).norm()));
  // A sphere's bounding box is a cube whose side is the diameter: V = pi/6 side^3 (polygonal: a little less).
  const double side = (hi - lo).maxCoeff();
  REQUIRE((hi - lo).minCoeff() == Approx(side).epsilon(1e-3));
  REQUIRE(volume <= M_PI / 6 * side * side * side);
  REQUIRE(volume > 0.97 * M_PI / 6 * side * side * side);

  const Vec3 c = vec(j.at("injection_point"));
  REQUIRE(((c - lo).minCoeff() > 0 && (hi - c).minCoeff() > 0));
  const double depth = j.at("injection_depth").get<double>();
  REQUIRE(depth > 0);
  REQUIRE(depth <= 0.5 * side + 1e-9);
  REQUIRE(depth > 0.45 * side);  // the default point is deep: near the centre of a sphere

  REQUIRE(vec(j.at("frame").at("center")).allFinite());
  REQUIRE(j.at("frame").at("scale").get<double>() > depth);

  const json& inv = j.at("inverted_domain");
  const Vec3 ilo = vec(inv.at("bounding_box").at("min")), ihi = vec(inv.at("bounding_box").at("max"));
  REQUIRE(inv.at("diameter").get<double>() == Approx((ihi - ilo).norm()));
  const double rmin = inv.at("min_radius").get<double>(), rmax = inv.at("max_radius").get<double>();
  REQUIRE(rmin > 0);
  REQUIRE(rmax >= rmin);
  // The inverted domain contains the ball of radius min_radius about the origin and lies in that of max_radius.
  for (int i = 0; i < 3; ++i) {
    REQUIRE(ihi[i] >= rmin * (1 - 1e-9));
    REQUIRE(ihi[i] <= rmax * (1 + 1e-9));
    REQUIRE(ilo[i] <= -rmin * (1 - 1e-9));
    REQUIRE(ilo[i] >= -rmax * (1 + 1e-9));
  }
  // Its vertices lie between the two radii; its flat faces dip a little inside the smaller sphere.
  const double ivol = inv.at("volume").get<double>();
  REQUIRE(ivol >= 4.0 / 3 * M_PI * std::pow(rmin, 3) * 0.99);
  REQUIRE(ivol <= 4.0 / 3 * M_PI * std::pow(rmax, 3) * (1 + 1e-6));
}

TEST_CASE("inspect of a cube written by the test reports its exact measures and the frame of docs/cli.md", "[cli][inspect]") {
  const fs::path dir = scratch_dir("cli_inspect_cube");
  const double s = 0.5;
  write_mesh(dir / "cube.off", make_cube(s));
  const Vec3 c(0.1, 0.2, 0.3);
  const ToolResult r = run_tool({"inspect", (dir / "cube.off").string(), "--injection", "0.1,0.2,0.3"}, dir / "io");
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  const json j = json::parse(r.out);
  REQUIRE(j.at("input") == (dir / "cube.off").string());
  REQUIRE(j.at("repairs").empty());
  REQUIRE(j.at("vertices") == 8);
  REQUIRE(j.at("faces") == 12);
  REQUIRE(j.at("components") == 1);
  REQUIRE(j.at("genus") == 0);
  REQUIRE(j.at("volume").get<double>() == Approx(std::pow(2 * s, 3)));
  REQUIRE(j.at("area").get<double>() == Approx(6 * std::pow(2 * s, 2)));
  REQUIRE((vec(j.at("bounding_box").at("min")) - Vec3(-s, -s, -s)).norm() < 1e-12);
  REQUIRE((vec(j.at("bounding_box").at("max")) - Vec3(s, s, s)).norm() < 1e-12);
  REQUIRE(j.at("bounding_box").at("diagonal").get<double>() == Approx(2 * s * std::sqrt(3.0)));
  REQUIRE((vec(j.at("injection_point")) - c).norm() < 1e-12);
  REQUIRE(j.at("injection_depth").get<double>() == Approx(s - c.z()));  // the nearest face is z = s
  // --margin: "normalization scale = margin times the largest distance from the injection point to the input"
  // (default 1.05); the farthest point of a cube from c is a corner.
  double far = 0, near = 1e9;
  for (const Vec3& corner : make_cube(s).vertices) {
    far = std::max(far, (corner - c).norm());
    near = std::min(near, (corner - c).norm());
  }
  const double scale = j.at("frame").at("scale").get<double>();
  REQUIRE(scale == Approx(1.05 * far));
  // Inverted, a point at distance d from c lies at radius scale / d: the nearest corner is the farthest.
  REQUIRE(j.at("inverted_domain").at("max_radius").get<double>() == Approx(scale / near));
  REQUIRE(j.at("inverted_domain").at("min_radius").get<double>() <= scale / far * (1 + 1e-9));

  SECTION("an inward cube is repaired and reported as such") {
    SurfaceMesh inward = make_cube(s);
    for (auto& f : inward.faces) std::swap(f[1], f[2]);
    write_mesh(dir / "inward.off", inward);
    const ToolResult w = run_tool({"inspect", (dir / "inward.off").string()}, dir / "io");
    INFO(w.describe());
    REQUIRE(w.exit_code == 0);
    const json k = json::parse(w.out);
    REQUIRE(!k.at("repairs").empty());
    REQUIRE(k.at("volume").get<double>() == Approx(std::pow(2 * s, 3)));
  }
}

TEST_CASE("--repair fills the open box's hole: inspect and run exit 0 and report the repair", "[cli][repair]") {
  const fs::path dir = scratch_dir("cli_repair");
  const fs::path box = write_open_box(dir), out = dir / "out";
  const ToolResult i = run_tool({"inspect", box.string(), "--repair"}, dir / "io", within(30.0));
  INFO(i.describe());
  REQUIRE(i.exit_code == 0);
  const json j = json::parse(i.out);
  REQUIRE(j.at("input_repair").at("method") == json::array({"fill_holes"}));
  CHECK(j.at("input_repair").at("boundary_edges_before") == 4);
  CHECK(j.at("volume").get<double>() == Approx(1.0).epsilon(1e-9));  // the unit cube again
  // The patch's centre lies half a side from the rim: 0.5 / sqrt(3) of the diagonal at most.
  CHECK(j.at("input_repair").at("hausdorff").get<double>() <= 0.5 / std::sqrt(3.0) + 1e-12);
  CHECK(j.at("input_repair").at("hausdorff").get<double>() > 0.2);

  const ToolResult r = run_tool(cat({"run", box.string(), "--out", out.string(), "--repair"}, kTinyLevelSet),
                                dir / "io", within(120.0));
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.find("repaired by fill_holes") != std::string::npos);  // the warning
  const json report = json::parse(std::ifstream(out / "report.json"));
  CHECK(report.at("options").at("validation").at("repair") == true);
  CHECK(report.at("input_repair").at("method") == json::array({"fill_holes"}));
  CHECK(report.at("input_repair").at("faces_before") == 10);
  CHECK(report.at("leaves").at(0).at("volume").get<double>() == Approx(1.0).epsilon(1e-9));
}

// ---------------------------------------------------------------------------------------------------- exit codes

TEST_CASE("exit 64: unknown options and bad values, before anything is written", "[cli][exit]") {
  const fs::path dir = scratch_dir("cli_exit_64");
  const fs::path out = dir / "out";
  std::ofstream(dir / "mesh.txt") << "not a mesh format\n";
  const std::vector<std::vector<std::string>> cases = {
      {"run", "builtin:sphere", "--out", out.string(), "--no-such-option"},
      {"run", "builtin:sphere", "--out", out.string(), "--fem-eps1", "-1"},
      {"run", "builtin:sphere", "--out", out.string(), "--backend", "spectral"},
      {"run", "builtin:sphere", "--out", out.string(), "--leaves", "three"},
      {"run", "builtin:sphere", "--out", out.string(), "--format", "vtk"},
      {"run", "builtin:sphere", "--out", out.string(), "--injection", "0,0"},
      {"run", "builtin:sphere", "--out", out.string(), "--threads", "0"},
      {"run", "builtin:sphere", "--out", out.string(), "--leaf-faces", "3"},
      {"run", "builtin:sphere", "--out", out.string(), "--leaf-faces", "500", "--same-triangulation"},
      {"run", "builtin:sphere", "--out", out.string(), "--ls-resolution", "8", "--backend", "levelset"},
      {"run", "builtin:cylinder", "--out", out.string()},
      {"run", (dir / "mesh.txt").string(), "--out", out.string()},  // unknown file extension
      {"run", "builtin:sphere"},                                     // --out is required
      {"inspect", "builtin:sphere", "--no-such-option"},
      {"frobnicate"},
      {},  // no command
  };
  for (const auto& args : cases) {
    const ToolResult r = run_tool(args, dir / "io", within(20.0));
    INFO(r.describe());
    CHECK(r.exit_code == 64);
    CHECK(!r.err.empty());  // says why
    CHECK(!fs::exists(out));
  }
}

TEST_CASE("exit 65: an open mesh and an injection point outside, before anything is written", "[cli][exit]") {
  const fs::path dir = scratch_dir("cli_exit_65");
  const fs::path box = write_open_box(dir), out = dir / "out";
  {
    const ToolResult r = run_tool({"run", box.string(), "--out", out.string()}, dir / "io", within(30.0));
    INFO(r.describe());
    CHECK(r.exit_code == 65);
    CHECK(r.err.find(box.string()) != std::string::npos);  // the message names the file
    CHECK(r.err.find("--repair") != std::string::npos);    // and the option that makes it valid
    CHECK(!fs::exists(out));
  }
  {
    const ToolResult r = run_tool({"inspect", box.string()}, dir / "io", within(30.0));
    INFO(r.describe());
    CHECK(r.exit_code == 65);
    CHECK(r.out.empty());
  }
  // Outside, on the surface (a face of the cube) and just outside: docs/cli.md, --injection.
  const fs::path cube = dir / "cube.off";
  write_mesh(cube, make_cube(0.5));
  for (const std::string point : {"5,5,5", "0.5,0,0", "0.5001,0.1,0.1"}) {
    for (const std::string& input : {cube.string(), std::string("builtin:sphere")}) {
      if (input != cube.string() && point != "5,5,5") continue;
      const ToolResult r = run_tool({"run", input, "--out", out.string(), "--injection", point}, dir / "io",
                                    within(30.0));
      INFO(r.describe());
      CHECK(r.exit_code == 65);
      CHECK(!fs::exists(out));
      const ToolResult i = run_tool({"inspect", input, "--injection", point}, dir / "io", within(30.0));
      INFO(i.describe());
      CHECK(i.exit_code == 65);
      CHECK(i.out.empty());
    }
  }
  // The same cube from a point inside is fine: the refusals above are the point's.
  const ToolResult ok = run_tool({"inspect", cube.string(), "--injection", "0.4999,0.1,0.1"}, dir / "io");
  INFO(ok.describe());
  CHECK(ok.exit_code == 0);
}

TEST_CASE("exit 66: a missing input file or run folder", "[cli][exit]") {
  const fs::path dir = scratch_dir("cli_exit_66");
  const fs::path out = dir / "out";
  fs::create_directories(dir / "not_a_run");
  const std::vector<std::vector<std::string>> cases = {
      {"run", (dir / "missing.off").string(), "--out", out.string()},
      {"run", dir.string(), "--out", out.string()},  // a folder is not a mesh file
      {"inspect", (dir / "missing.ply").string()},
      {"render", (dir / "not_a_run").string(), "--out", (dir / "x.png").string()},
      {"render", (dir / "missing_run").string()},
  };
  for (const auto& args : cases) {
    const ToolResult r = run_tool(args, dir / "io", within(20.0));
    INFO(r.describe());
    CHECK(r.exit_code == 66);
    CHECK(!r.err.empty());
    CHECK(!fs::exists(out));
    CHECK(!fs::exists(dir / "x.png"));
  }
}

TEST_CASE("exit 70: a FEM surgery that cannot resolve the singularity ends the run, the leaves so far are written", "[cli][exit]") {
  // docs/cli.md, --fem-surgery-patience: "end the run with a solver error (70, leaves kept)". With the area
  // criterion at theta 0.5 every face of a torus is degenerate, far more than t2, and removing them all cannot
  // lower the genus: refused on every step, so the run fails at the end of step `patience`.
  const fs::path dir = scratch_dir("cli_exit_70");
  write_mesh(dir / "torus.off", make_torus(0.5, 0.2, 24, 10));
  const fs::path out = dir / "out";
  const ToolResult r = run_tool({"run", (dir / "torus.off").string(), "--out", out.string(), "--backend", "fem",
                                 "--fem-surgery", "area", "--fem-surgery-theta", "0.5", "--fem-surgery-patience", "2",
                                 "--leaves", "0", "--max-steps", "20", "--no-pictures"},
                                dir / "io");
  INFO(r.describe());
  REQUIRE(r.exit_code == 70);
  REQUIRE(r.err.find("solver failure") != std::string::npos);
  const json report = check_run_folder(out, ".ply");
  REQUIRE(report.at("converged") == false);
  REQUIRE(report.at("stop_reason") == "solver_error");
  REQUIRE(report.at("error").get<std::string>().find("surgery") != std::string::npos);
  // --leaves 0 writes every step: steps 0 .. the last completed one, before the failing step.
  REQUIRE(report.at("steps").get<int>() >= 1);
  REQUIRE(report.at("steps").get<int>() < 20);
  REQUIRE(report.at("leaves").size() == report.at("steps").get<std::size_t>() + 1);
  REQUIRE(report.at("leaves").back().at("step") == report.at("steps"));
}

TEST_CASE("exit 70: a tet mesh over --fem-max-tet-vertices fails the run before any leaf, and no folder is made", "[cli][exit]") {
  const fs::path dir = scratch_dir("cli_exit_70_setup");
  const fs::path out = dir / "out";
  const ToolResult r = run_tool({"run", "builtin:sphere", "--out", out.string(), "--backend", "fem",
                                 "--fem-max-tet-vertices", "1000", "--leaves", "3", "--max-steps", "3", "--no-pictures"},
                                dir / "io");
  INFO(r.describe());
  REQUIRE(r.exit_code == 70);
  REQUIRE(r.err.find("1000") != std::string::npos);  // the message names the cap
  REQUIRE(!fs::exists(out));
  REQUIRE(leftovers_beside(out).empty());
}

TEST_CASE("exit 73: an output folder that exists and is not empty, or that cannot be created", "[cli][exit]") {
  const fs::path dir = scratch_dir("cli_exit_73");
  const fs::path full = dir / "full";
  fs::create_directories(full);
  std::ofstream(full / "marker.txt") << "keep me\n";
  std::ofstream(dir / "file.txt") << "a regular file\n";
  const std::vector<std::vector<std::string>> cases = {
      {"run", "builtin:sphere", "--out", full.string()},
      {"run", "builtin:sphere", "--out", (dir / "file.txt" / "out").string()},  // parent is a regular file
      {"run", "builtin:sphere", "--out", (dir / "missing" / "out").string()},   // parent missing
      {"run", "builtin:sphere", "--out", (dir / "file.txt").string()},          // a file, not a folder
      {"map", "builtin:sphere", "deform:0.1", "--out", full.string()},
  };
  // A run that would take a minute: refused before it starts, not after it (else the 20 s limit stops it).
  const std::vector<std::string> long_run = {"--backend", "levelset", "--ls-resolution", "32", "--ls-original-resolution", "32", "--max-steps", "100",
                                             "--sphericity", "1e-9"};
  for (const auto& args : cases) {
    const ToolResult r = run_tool(cat(args, long_run), dir / "io", within(20.0));
    INFO(r.describe());
    CHECK(r.exit_code == 73);
  }
  const ToolResult r = run_tool({"run", "builtin:sphere", "--out", full.string()}, dir / "io", within(20.0));
  CHECK(r.err.find("--force") != std::string::npos);  // the message tells the way out
  CHECK(read_file(full / "marker.txt") == "keep me\n");
  CHECK(std::distance(fs::directory_iterator(full), fs::directory_iterator()) == 1);
  CHECK(read_file(dir / "file.txt") == "a regular file\n");
  CHECK(!fs::exists(dir / "missing"));
}

TEST_CASE("exit 74: writing a leaf fails part-way (file size limit), and nothing is left behind", "[cli][exit]") {
  // RLIMIT_FSIZE makes write() fail with EFBIG past 16 KiB, as a full disk would: the first leaf cannot be written.
  const fs::path dir = scratch_dir("cli_exit_74_write");
  const fs::path out = dir / "out", input = small_sphere(dir);
  REQUIRE(fs::file_size(input) > 16 * 1024);  // leaf 0 is the input: as large in OFF, larger in binary PLY
  ToolOptions o;
  o.file_size_limit = 16 * 1024;
  const ToolResult r = run_tool(cat({"run", input.string(), "--out", out.string()}, kTinyLevelSet), dir / "io", o);
  INFO(r.describe());
  REQUIRE(r.term_signal == 0);
  REQUIRE(r.exit_code == 74);
  REQUIRE(r.err.find("I/O error") != std::string::npos);
  REQUIRE(!fs::exists(out));
  REQUIRE(leftovers_beside(out).empty());  // the staging folder is removed
}

TEST_CASE("exit 74: an input file that delivers fewer bytes than its size", "[cli][exit]") {
  // A sysfs attribute reports 4096 bytes and reads a few: "reading failed part-way" on a real file.
  const fs::path pseudo = "/sys/devices/system/cpu/online";
  if (!fs::is_regular_file(pseudo) || fs::file_size(pseudo) <= read_file(pseudo).size()) {
    WARN("no sysfs file shorter than its size here; case not checked");
    return;
  }
  const fs::path dir = scratch_dir("cli_exit_74_read");
  fs::create_symlink(pseudo, dir / "pseudo.off");
  const ToolResult r = run_tool({"inspect", (dir / "pseudo.off").string()}, dir / "io", within(20.0));
  INFO(r.describe());
  REQUIRE(r.exit_code == 74);
  REQUIRE(r.err.find("I/O error") != std::string::npos);
  REQUIRE(r.out.empty());
}

TEST_CASE("exit 130: SIGINT in mid-run of the level set writes the leaves so far, whole", "[cli][exit][interrupt]") {
  const fs::path dir = scratch_dir("cli_exit_130");
  const fs::path out = dir / "out";
  ToolOptions o;
  o.interrupt_when_stderr_has = "levelset step 2 ";  // --verbose: one line per finished step
  const ToolResult r = run_tool({"run", "builtin:default", "--out", out.string(), "--backend", "levelset",
                                 "--ls-resolution", "32", "--ls-original-resolution", "32", "--leaves", "3", "--max-steps", "500", "--sphericity", "1e-9",
                                 "--no-pictures", "--verbose"},
                                dir / "io", o);
  INFO(r.describe());
  REQUIRE(r.interrupted);
  REQUIRE(r.term_signal == 0);
  REQUIRE(r.exit_code == 130);
  REQUIRE(r.err.find("interrupted") != std::string::npos);
  const json report = check_run_folder(out, ".ply");
  REQUIRE(report.at("converged") == false);
  REQUIRE(report.at("stop_reason") == "interrupted");
  REQUIRE(report.at("steps").get<int>() >= 2);
  REQUIRE(report.at("steps").get<int>() < 500);
  REQUIRE(report.at("leaves").size() == 3);
  REQUIRE(report.at("leaves").back().at("step") == report.at("steps"));
}

TEST_CASE("exit 130: SIGINT in mid-run of the FEM writes the leaves so far, whole", "[cli][exit][interrupt]") {
  const fs::path dir = scratch_dir("cli_exit_130_fem");
  write_mesh(dir / "ellipsoid.off", make_ellipsoid(Vec3(0.5, 0.35, 0.25), 3));
  const fs::path out = dir / "out";
  ToolOptions o;
  o.interrupt_when_stderr_has = "fem step 1 ";
  const ToolResult r = run_tool({"run", (dir / "ellipsoid.off").string(), "--out", out.string(), "--backend", "fem",
                                 "--leaves", "0", "--max-steps", "500", "--sphericity", "1e-9", "--no-pictures",
                                 "--verbose"},
                                dir / "io", o);
  INFO(r.describe());
  REQUIRE(r.interrupted);
  REQUIRE(r.term_signal == 0);
  REQUIRE(r.exit_code == 130);
  const json report = check_run_folder(out, ".ply");
  REQUIRE(report.at("converged") == false);
  REQUIRE(report.at("stop_reason") == "interrupted");
  REQUIRE(report.at("steps").get<int>() >= 1);
  REQUIRE(report.at("leaves").size() == report.at("steps").get<std::size_t>() + 1);
}

TEST_CASE("exit 130: SIGTERM during the first tet meshing is answered within 2 s, with the report and leaf 0", "[cli][exit][interrupt][resources]") {
  // Cells 40 times finer than the default make Mesh_3's first call on this sphere take over a minute; validation
  // and setup take a fraction of a second, so 3 s in, the tet meshing runs (the report's error and timing say so).
  const fs::path dir = scratch_dir("cli_exit_130_tets");
  const fs::path out = dir / "out";
  ToolOptions o = within(30.0);
  o.interrupt_after_s = 3.0;
  o.interrupt_signal = SIGTERM;
  const ToolResult r = run_tool({"run", "builtin:sphere", "--out", out.string(), "--backend", "fem", "--injection",
                                 "0.1,0.05,0", "--fem-cell-size", "0.025", "--fem-max-tet-vertices", "100000000",
                                 "--leaves", "3", "--no-pictures"},
                                dir / "io", o);
  INFO(r.describe());
  REQUIRE(r.interrupted);
  REQUIRE(r.term_signal == 0);
  REQUIRE(r.exit_code == 130);
  CHECK(r.seconds - r.interrupt_s < 2.0);
  REQUIRE(r.err.find("tet meshing was interrupted; the leaves computed so far are written") != std::string::npos);
  const json report = check_run_folder(out, ".ply");
  REQUIRE(report.at("stop_reason") == "interrupted");
  REQUIRE(report.at("stopped").at("stage") == "flow");
  REQUIRE(report.at("stopped").at("error").get<std::string>().find("tet meshing") != std::string::npos);
  REQUIRE(report.at("steps") == 0);
  REQUIRE(report.at("flow_steps").empty());
  REQUIRE(report.at("leaves").size() == 1);  // leaf 0, the input, bit for bit
  CHECK(read_mesh(out / "leaf_0000.ply").faces.size() == make_sphere(0.5, 5).faces.size());
  CHECK(report.at("timing").at("stages").at("tet_meshing").get<double>() > 1.0);  // it ran until the signal
  // The containment and the geometric checks never started; the warnings say so and why.
  REQUIRE(report.at("stopped").at("skipped") == json::array({"leaf_containment", "metrics"}));
  REQUIRE(!report.at("metrics").contains("nesting_violations"));
  bool warned = false;
  for (const json& w : report.at("warnings")) {
    warned |= w.get<std::string>().find("not contained: consecutive leaves may cross (the run was interrupted during the flow)") != std::string::npos;
  }
  CHECK(warned);
}

TEST_CASE("exit 130: SIGINT after the flow, during the leaves' post-processing, still writes every leaf", "[cli][exit][interrupt][resources]") {
  // The flow ends at its step cap (step 2); --leaf-faces then decimates the level set's leaves, which takes
  // 10 s and more. The signal comes once the last step is on stderr: in the first front's distance to the input
  // (the metrics), the containment or the simplification.
  const fs::path dir = scratch_dir("cli_exit_130_post");
  const fs::path out = dir / "out";
  ToolOptions o;
  o.interrupt_when_stderr_has = "levelset step 2 ";
  const ToolResult r = run_tool(cat({"run", "builtin:bumpy", "--out", out.string(), "--leaf-faces", "300", "--verbose"},
                                    {"--backend", "levelset", "--ls-resolution", "32", "--ls-original-resolution", "32",
                                     "--leaves", "3", "--max-steps", "2", "--sphericity", "1e-9"}),
                                dir / "io", o);
  INFO(r.describe());
  REQUIRE(r.interrupted);
  REQUIRE(r.exit_code == 130);
  CHECK(r.seconds - r.interrupt_s < 2.0);
  const json report = check_run_folder(out, ".ply");
  // The flow itself finished: its stop reason is its own; `stopped` says what the interrupt cut short.
  REQUIRE(report.at("stop_reason") == "max_steps");
  REQUIRE(report.at("steps") == 2);
  REQUIRE(report.at("leaves").size() == 3);
  const std::string stage = report.at("stopped").at("stage");
  REQUIRE((stage == "metrics" || stage == "leaf_containment" || stage == "leaf_simplification"));
  const json skipped = report.at("stopped").at("skipped");
  REQUIRE(std::find(skipped.begin(), skipped.end(), "leaf_simplification") != skipped.end());
  REQUIRE(std::find(skipped.begin(), skipped.end(), "pictures") != skipped.end());
  for (const json& leaf : report.at("leaves")) CHECK(!leaf.contains("simplification"));  // written whole
  CHECK(report.at("leaves").back().at("faces").get<int>() > 300);
  CHECK(!fs::exists(out / "sections.png"));
  bool warned = false;
  for (const json& w : report.at("warnings")) {
    warned |= w.get<std::string>().find("not simplified: they keep every face (the run was interrupted during the " +
                                        std::string(stage == "leaf_simplification" ? "leaf simplification"
                                                    : stage == "leaf_containment"  ? "leaf containment"
                                                                                   : "metrics") +
                                        ")") != std::string::npos;
  }
  CHECK(warned);
}

TEST_CASE("exit 70: --max-memory below the run's needs stops it cleanly, naming the bound, with a report", "[cli][exit][memory]") {
  // Any process holds more than 1 MiB: the watcher's first sample is over the bound. Without the input's
  // self-intersection test (validation's one poll) the run stops at the first poll of the level set's first
  // grid, and the leaves so far (leaf 0, the input) and the report are written.
  const fs::path dir = scratch_dir("cli_exit_70_memory");
  const fs::path out = dir / "out";
  const ToolResult r = run_tool(cat({"run", small_sphere(dir).string(), "--out", out.string(), "--max-memory", "1",
                                     "--no-self-intersection-check"},
                                    kQuickLevelSet),
                                dir / "io", within(20.0));
  INFO(r.describe());
  REQUIRE(r.term_signal == 0);
  REQUIRE(r.exit_code == 70);
  REQUIRE(r.err.find("the memory bound of 1 MiB was exceeded") != std::string::npos);
  REQUIRE(r.err.find("--max-memory") != std::string::npos);
  const json report = check_run_folder(out, ".ply");
  REQUIRE(report.at("stop_reason") == "max_memory");
  REQUIRE(report.at("stopped").at("reason") == "max_memory");
  REQUIRE(report.at("options").at("max_memory_mb") == 1.0);
  REQUIRE(report.at("leaves").size() == 1);
  REQUIRE(report.at("peak_rss_mb").get<double>() > 1.0);
  // With it, the run stops in the validation, before there is a leaf to write.
  const ToolResult early = run_tool(
      cat({"run", small_sphere(dir).string(), "--out", (dir / "early").string(), "--max-memory", "1"}, kQuickLevelSet),
      dir / "io", within(20.0));
  INFO(early.describe());
  CHECK(early.exit_code == 70);
  CHECK(early.err.find("the memory bound of 1 MiB was exceeded during the validation") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "early"));
  const ToolResult bad = run_tool({"run", "builtin:sphere", "--out", (dir / "bad").string(), "--max-memory", "-5"},
                                  dir / "io", within(20.0));
  CHECK(bad.exit_code == 64);
}

// ---------------------------------------------------------------------------------------------------- --force

TEST_CASE("--force replaces an existing folder only once the new run is complete", "[cli][force]") {
  const fs::path dir = scratch_dir("cli_force");
  const fs::path out = dir / "out", input = small_sphere(dir);
  fs::create_directories(out);
  std::ofstream(out / "marker.txt") << "old run\n";
  const fs::path box = write_open_box(dir);

  SECTION("a run that fails keeps the old folder as it was") {
    const std::vector<std::pair<std::vector<std::string>, int>> failing = {
        {{"run", input.string(), "--out", out.string(), "--force", "--fem-eps1", "-1"}, 64},
        {{"run", input.string(), "--out", out.string(), "--force", "--backend", "levelset", "--ls-band", "1"}, 64},
        {{"run", box.string(), "--out", out.string(), "--force"}, 65},
        {{"run", input.string(), "--out", out.string(), "--force", "--injection", "5,5,5"}, 65},
        {{"run", (dir / "missing.off").string(), "--out", out.string(), "--force"}, 66},
        {{"run", "builtin:sphere", "--out", out.string(), "--force", "--fem-max-tet-vertices", "1000"}, 70},
    };
    for (const auto& [args, code] : failing) {
      const ToolResult r = run_tool(args, dir / "io", within(30.0));
      INFO(r.describe());
      CHECK(r.exit_code == code);
      CHECK(read_file(out / "marker.txt") == "old run\n");
      CHECK(std::distance(fs::directory_iterator(out), fs::directory_iterator()) == 1);
      CHECK(leftovers_beside(out).empty());
    }
  }
  SECTION("a run that succeeds replaces it whole") {
    const ToolResult r = run_tool(
        cat({"run", input.string(), "--out", out.string(), "--force", "--format", "obj", "--quiet"}, kTinyLevelSet),
        dir / "io");
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    CHECK(r.err.empty());  // --quiet
    CHECK(!fs::exists(out / "marker.txt"));
    const json report = check_run_folder(out, ".obj");
    CHECK(report.at("input") == input.string());
    CHECK(report.at("leaves").size() == 2);
  }
  SECTION("an empty existing folder needs no --force") {
    fs::remove(out / "marker.txt");
    const ToolResult r = run_tool(cat({"run", input.string(), "--out", out.string()}, kTinyLevelSet), dir / "io");
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    check_run_folder(out, ".ply");
  }
}

// ---------------------------------------------------------------------------------------------------- run, render

TEST_CASE("run writes the documented files: leaves from the input inwards, report.json and the pictures", "[cli][run]") {
  const fs::path& out = finished_run();  // builtin:sphere, kQuickLevelSet, pictures on
  const json report = check_run_folder(out, ".ply");
  CHECK(report.at("input") == "builtin:sphere");
  CHECK(report.at("backend") == "levelset");
  CHECK(report.at("converged") == false);
  CHECK(report.at("stop_reason") == "max_steps");
  CHECK(report.at("steps") == 3);
  REQUIRE(report.at("leaves").size() == 3);  // --leaves 3: first and last included
  for (int k = 0; k < 3; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "leaf_%04d.ply", k);
    CHECK(report.at("leaves")[k].at("file") == name);
  }
  CHECK(report.at("leaves")[0].at("step") == 0);
  CHECK(report.at("leaves")[2].at("step") == 3);
  // Outermost to innermost.
  CHECK(report.at("leaves")[1].at("volume").get<double>() < report.at("leaves")[0].at("volume").get<double>());
  CHECK(report.at("leaves")[2].at("volume").get<double>() < report.at("leaves")[1].at("volume").get<double>());

  // leaf_0000 is the input: the same mesh inspect describes.
  const fs::path dir = scratch_dir("cli_run_files");
  const ToolResult i = run_tool({"inspect", "builtin:sphere"}, dir / "io");
  INFO(i.describe());
  REQUIRE(i.exit_code == 0);
  const json in = json::parse(i.out);
  const SurfaceMesh leaf0 = read_mesh(out / "leaf_0000.ply");
  CHECK(int(leaf0.vertices.size()) == in.at("vertices").get<int>());
  CHECK(int(leaf0.faces.size()) == in.at("faces").get<int>());
  CHECK(report.at("leaves")[0].at("volume").get<double>() == Approx(in.at("volume").get<double>()));

  CHECK(has_png_signature(out / "sections.png"));
  CHECK(read_file(out / "viewer.html").find("<html") != std::string::npos);
  CHECK(read_file(out / "paraview" / "leaves.pvd").find("VTKFile") != std::string::npos);
}

TEST_CASE("run --same-triangulation on a textured OBJ writes every leaf with the input's UV atlas, seams included",
          "[cli][run][texture]") {
  // A sphere with a six-chart atlas (chart_atlas): the chart borders are seams, where one vertex has a UV per
  // chart. docs/mapping.md, Textures.
  const fs::path dir = scratch_dir("cli_texture"), out = dir / "out";
  fs::create_directories(dir / "input");
  const SurfaceMesh sphere = make_sphere(0.5, 3);
  TextureCoords uv = chart_atlas(sphere);
  uv.material_library = "atlas.mtl";
  uv.material = "atlas";
  { std::ofstream(dir / "input" / "atlas.mtl") << "newmtl atlas\nmap_Kd atlas.png\n"; }
  const fs::path input = dir / "input" / "sphere.obj";
  write_mesh(input, sphere, &uv);
  // The seams: vertices with a UV in more than one chart.
  std::map<int, std::set<int>> uvs_of;
  for (std::size_t i = 0; i < sphere.faces.size(); ++i)
    for (int j = 0; j < 3; ++j) uvs_of[sphere.faces[i][j]].insert(uv.face[i][j]);
  const auto seam_vertices = std::count_if(uvs_of.begin(), uvs_of.end(), [](const auto& e) { return e.second.size() > 1; });
  REQUIRE(seam_vertices > 50);

  const ToolResult r = run_tool({"run", input.string(), "--out", out.string(), "--same-triangulation", "--format",
                                 "obj", "--leaves", "3", "--max-steps", "3", "--sphericity", "1e-9", "--injection",
                                 "0.05,0,0", "--no-pictures", "--quiet"},
                                dir / "io", within(120.0));
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  const json report = parse_json_file(out / "report.json");
  REQUIRE(report.at("leaves").size() == 3);
  for (const json& leaf : report.at("leaves")) {
    const fs::path file = out / leaf.at("file").get<std::string>();
    INFO(file.string());
    TextureCoords back;
    const SurfaceMesh m = read_mesh(file, &back);
    // The input's faces and per-corner UVs, so each seam vertex keeps one UV per chart and the charts meet
    // along the same vertices: the seam does not open in 3D, and no chart's texture moves on its faces.
    REQUIRE(m.faces == sphere.faces);
    CHECK(back.uv == uv.uv);
    CHECK(back.face == uv.face);
    CHECK(back.material == "atlas");
    CHECK(fs::equivalent(out / back.material_library, dir / "input" / "atlas.mtl"));
    // The leaf is not the input (the flow moved it), and no triangle is mirrored against the input's, which
    // would flip the texture on it.
    if (leaf.at("step").get<int>() > 0) CHECK(enclosed_volume(m) < 0.99 * enclosed_volume(sphere));
    int mirrored = 0;
    for (std::size_t i = 0; i < m.faces.size(); ++i) {
      const Face& f = m.faces[i];
      const Vec3 n = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
      const Vec3 n0 = (sphere.vertices[f[1]] - sphere.vertices[f[0]]).cross(sphere.vertices[f[2]] - sphere.vertices[f[0]]);
      if (n.dot(n0) <= 0) ++mirrored;
    }
    CHECK(mirrored == 0);
  }
}

TEST_CASE("render draws a finished run as PNG", "[cli][render]") {
  const fs::path& run = finished_run();
  const fs::path dir = scratch_dir("cli_render");
  const fs::path png = dir / "x.png";
  {
    const ToolResult r = run_tool({"render", run.string(), "--out", png.string()}, dir / "io");
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    CHECK(has_png_signature(png));
    CHECK(r.out.find(png.string()) != std::string::npos);  // prints what it wrote
  }
  {
    const ToolResult r = run_tool({"render", run.string(), "--plane", "z", "--width", "600", "--out",
                                   (dir / "z.png").string(), "--viewer", (dir / "v.html").string()},
                                  dir / "io");
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE(has_png_signature(dir / "z.png"));
    const std::string png = read_file(dir / "z.png");  // IHDR: big-endian width at byte 16
    const unsigned width = (unsigned(uint8_t(png[16])) << 24) | (unsigned(uint8_t(png[17])) << 16) |
                           (unsigned(uint8_t(png[18])) << 8) | unsigned(uint8_t(png[19]));
    CHECK(width == 600);
    CHECK(read_file(dir / "v.html").find("<html") != std::string::npos);
  }
  {
    // Without --out: RUN_DIR/section.png.
    fs::remove(run / "section.png");
    const ToolResult r = run_tool({"render", run.string()}, dir / "io");
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    CHECK(has_png_signature(run / "section.png"));
    CHECK(r.out.find((run / "section.png").string()) != std::string::npos);
  }
  {
    const ToolResult r = run_tool({"render", run.string(), "--plane", "sideways", "--out", (dir / "bad.png").string()},
                                  dir / "io");
    INFO(r.describe());
    CHECK(r.exit_code == 64);
    CHECK(!fs::exists(dir / "bad.png"));
  }
}

TEST_CASE("an --out with a trailing slash names the same folder", "[cli][run]") {
  // Known bug: check_output_dir (src/foliate/pipeline/report.cpp) takes the parent of "out/" to be out itself, and
  // write_folder_atomically (src/foliate/core/atomic_file.cpp) puts its staging folder inside the target and
  // then tries to rename the target into itself: 73 either way, after the whole run when out/ exists.
  const fs::path dir = scratch_dir("cli_trailing_slash");
  const fs::path input = small_sphere(dir);
  SECTION("a new folder") {
    const ToolResult r = run_tool(cat({"run", input.string(), "--out", (dir / "out").string() + "/"}, kTinyLevelSet), dir / "io");
    INFO(r.describe());
    CHECK(r.exit_code == 0);
    CHECK(fs::is_regular_file(dir / "out" / "report.json"));
  }
  SECTION("an existing empty folder") {
    fs::create_directories(dir / "out");
    const ToolResult r = run_tool(cat({"run", input.string(), "--out", (dir / "out").string() + "/"}, kTinyLevelSet), dir / "io");
    INFO(r.describe());
    CHECK(r.exit_code == 0);
    CHECK(fs::is_regular_file(dir / "out" / "report.json"));
  }
}

TEST_CASE("report.json names the input file's SHA-256, the threads of --threads and the libraries' versions", "[cli][run]") {
  const fs::path dir = scratch_dir("cli_threads_hash");
  const fs::path input = small_sphere(dir);
  const ToolResult r =
      run_tool(cat({"run", input.string(), "--out", (dir / "out").string(), "--threads", "1"}, kTinyLevelSet), dir / "io");
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  const json report = parse_json_file(dir / "out" / "report.json");
  CHECK(report.at("input_sha256") == file_sha256(input));
  CHECK(report.at("threads") == 1);
  for (const char* lib : {"cgal", "openvdb", "eigen", "tbb", "boost", "nlohmann_json"}) {
    INFO(lib);
    CHECK(report.at("dependencies").at(lib).get<std::string>().find('.') != std::string::npos);
  }
  // Without the flag, every core; an embedded shape has no file to hash.
  const ToolResult d = run_tool({"run", "builtin:sphere", "--out", (dir / "default").string(), "--backend", "levelset",
                                 "--ls-resolution", "16", "--ls-original-resolution", "16", "--leaves", "2",
                                 "--max-steps", "1", "--sphericity", "1e-9", "--no-pictures"},
                                dir / "io");
  INFO(d.describe());
  REQUIRE(d.exit_code == 0);
  const json def = parse_json_file(dir / "default" / "report.json");
  CHECK(def.at("threads") == int(std::thread::hardware_concurrency()));
  CHECK_FALSE(def.contains("input_sha256"));
}

// ---------------------------------------------------------------------------------------------------- map

namespace {

// Two poses of small_sphere(): the second deformed in code; a coarse level set, two flow steps.
std::vector<std::string> tiny_map(const fs::path& input, const fs::path& out) {
  return {"map", input.string(), "deform:0.1", "--out", out.string(), "--backend", "levelset", "--ls-resolution",
          "16", "--ls-original-resolution", "16", "--leaves", "2", "--max-steps", "2", "--sphericity", "1e-9", "--probes", "100", "--quiet"};
}

}  // namespace

TEST_CASE("map writes both leaf sequences and map.json, and --force replaces a folder once it is complete", "[cli][map]") {
  const fs::path dir = scratch_dir("cli_map");
  const fs::path input = small_sphere(dir), out = dir / "out";
  fs::create_directories(out);
  std::ofstream(out / "marker.txt") << "old map\n";
  {
    const ToolResult r = run_tool(cat(tiny_map(input, out), {"--force", "--ls-band", "1"}), dir / "io", within(30.0));
    INFO(r.describe());
    CHECK(r.exit_code == 64);
    CHECK(read_file(out / "marker.txt") == "old map\n");
  }
  {
    const ToolResult r = run_tool(tiny_map(input, out), dir / "io", within(30.0));  // no --force
    INFO(r.describe());
    CHECK(r.exit_code == 73);
    CHECK(read_file(out / "marker.txt") == "old map\n");
  }
  const ToolResult r = run_tool(cat(tiny_map(input, out), {"--force"}), dir / "io");
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());  // --quiet
  CHECK(!fs::exists(out / "marker.txt"));
  CHECK(leftovers_beside(out).empty());
  const json report = parse_json_file(out / "map.json");
  CHECK(report.at("command") == "map");
  CHECK(report.at("leaves") == 2);
  for (const std::string side : {"a", "b"}) {
    for (int k = 0; k < 2; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "leaf_%04d.obj", k);
      INFO(side << "/" << name);
      REQUIRE(fs::is_regular_file(out / side / name));
      CHECK(closed_and_oriented(read_mesh(out / side / name)));
    }
  }
  // Same connectivity on both sides, leaf by leaf: that is what the map is made of.
  CHECK(read_mesh(out / "a" / "leaf_0001.obj").faces == read_mesh(out / "b" / "leaf_0001.obj").faces);
  const int count = report.at("points").at("count").get<int>();
  CHECK(count == 100);
  for (const std::string file : {"probe_a.xyz", "probe_b.xyz"}) {
    const std::string text = read_file(out / file);
    CHECK(std::count(text.begin(), text.end(), '\n') >= count);
  }
}

TEST_CASE("map leaves no debris after a failed write, and --out DIR/ --force keeps DIR until the map is complete", "[cli][map]") {
  // Known bugs in apps/foliate/cmd_map.cpp: its staging folder "DIR.partial" is not removed when a write fails,
  // and for "DIR/" the staging folder is DIR/.partial, inside DIR, which is then removed with DIR before the
  // rename: the old folder is lost and nothing is written (exit 70).
  const fs::path dir = scratch_dir("cli_map_staging");
  const fs::path input = small_sphere(dir), out = dir / "out";
  SECTION("a failed write") {
    ToolOptions o;
    o.file_size_limit = 16 * 1024;
    const ToolResult r = run_tool(tiny_map(input, out), dir / "io", o);
    INFO(r.describe());
    REQUIRE(r.exit_code == 74);
    CHECK(!fs::exists(out));
    CHECK(leftovers_beside(out).empty());
  }
  SECTION("--out DIR/ --force") {
    fs::create_directories(out);
    std::ofstream(out / "marker.txt") << "old map\n";
    const ToolResult r = run_tool(cat(tiny_map(input, out.string() + "/"), {"--force"}), dir / "io");
    INFO(r.describe());
    CHECK(r.exit_code == 0);
    CHECK(fs::is_regular_file(out / "map.json"));
  }
}

// ---------------------------------------------------------------------------------------------------- resume

namespace {

/// Every leaf file's bytes, and the flow steps' figures of report.json but for timings.
struct RunContent {
  std::vector<std::string> leaves;
  json steps;
};

RunContent run_content(const fs::path& dir) {
  const json report = parse_json_file(dir / "report.json");
  RunContent c;
  for (const json& leaf : report.at("leaves")) c.leaves.push_back(read_file(dir / leaf.at("file").get<std::string>()));
  c.steps = report.at("flow_steps");
  return c;
}

void require_same_run(const fs::path& a, const fs::path& b) {
  const RunContent x = run_content(a), y = run_content(b);
  REQUIRE(x.leaves.size() == y.leaves.size());
  for (std::size_t k = 0; k < x.leaves.size(); ++k) {
    INFO("leaf " << k);
    CHECK(x.leaves[k] == y.leaves[k]);
  }
  CHECK(x.steps == y.steps);
}

}  // namespace

TEST_CASE("run --resume continues a stopped or killed run to the leaves of an uninterrupted one", "[cli][resume]") {
  for (const std::string backend : {"fem", "levelset"}) {
    DYNAMIC_SECTION(backend) {
      const fs::path dir = scratch_dir("cli_resume_" + backend);
      const std::vector<std::string> flow =
          backend == "fem" ? std::vector<std::string>{"--backend", "fem", "--leaves", "0", "--no-pictures", "--verbose"}
                           : std::vector<std::string>{"--backend", "levelset", "--ls-resolution", "32",
                                                      "--ls-original-resolution", "32", "--leaves", "0",
                                                      "--no-pictures", "--verbose"};
      const std::string steps = "6";
      const fs::path whole = dir / "whole";
      const ToolResult w = run_tool(cat({"run", "--out", whole.string(), "--max-steps", steps}, flow), dir / "io");
      INFO(w.describe());
      REQUIRE(w.exit_code == 0);
      REQUIRE(parse_json_file(whole / "report.json").at("steps") == 6);

      // Stopped by the step cap: the state is in DIR/state, and the resumed run replaces DIR.
      const fs::path split = dir / "split";
      const ToolResult a = run_tool(cat({"run", "--out", split.string(), "--max-steps", "2"}, flow), dir / "io");
      INFO(a.describe());
      REQUIRE(a.exit_code == 0);
      REQUIRE(fs::is_regular_file(split / "state" / "flow.state"));
      CHECK(leftovers_beside(split).empty());
      const ToolResult b = run_tool({"run", "--resume", split.string(), "--max-steps", steps, "--verbose"}, dir / "io");
      INFO(b.describe());
      REQUIRE(b.exit_code == 0);
      CHECK(b.err.find(backend + " step 2 ") == std::string::npos);  // the stored steps are not run again
      CHECK(b.err.find(backend + " step 3 ") != std::string::npos);
      require_same_run(whole, split);

      // Killed (SIGKILL, as timeout's second signal) in mid-run: the state is beside DIR, and DIR does not exist.
      const fs::path killed = dir / "killed";
      ToolOptions o;
      o.interrupt_when_stderr_has = backend + " step 3 ";
      o.interrupt_signal = SIGKILL;
      const ToolResult k = run_tool(cat({"run", "--out", killed.string(), "--max-steps", steps}, flow), dir / "io", o);
      INFO(k.describe());
      REQUIRE(k.term_signal == SIGKILL);
      REQUIRE(!fs::exists(killed));
      const ToolResult c = run_tool({"run", "--resume", killed.string(), "--max-steps", steps}, dir / "io");
      INFO(c.describe());
      REQUIRE(c.exit_code == 0);
      require_same_run(whole, killed);
      CHECK(leftovers_beside(killed).empty());
    }
  }
}

TEST_CASE("run --resume refuses other options, a folder with nothing to resume and a changed input", "[cli][resume][exit]") {
  const fs::path dir = scratch_dir("cli_resume_refused");
  const fs::path input = small_sphere(dir), out = dir / "out";
  const ToolResult a = run_tool(cat({"run", input.string(), "--out", out.string()}, kTinyLevelSet), dir / "io");
  INFO(a.describe());
  REQUIRE(a.exit_code == 0);
  REQUIRE(fs::is_regular_file(out / "state" / "flow.state"));  // stopped by --max-steps 1
  const auto code = [&](const std::vector<std::string>& args) {
    const ToolResult r = run_tool(args, dir / "io", within(30.0));
    INFO(r.describe());
    return r.exit_code;
  };
  CHECK(code({"run", "--resume", out.string(), "--alpha", "0.2"}) == 64);
  CHECK(code({"run", input.string(), "--resume", out.string()}) == 64);
  CHECK(code({"run", "--resume", (dir / "io").string()}) == 66);
  {
    std::ofstream(input, std::ios::app) << "\n";  // the same mesh, other bytes
    CHECK(code({"run", "--resume", out.string(), "--max-steps", "2"}) == 65);
  }
  // A run killed before writing its folder leaves its state beside it: a new run there needs --force.
  const fs::path beside = dir / ".again.state";
  fs::create_directories(beside);
  std::ofstream(beside / "command.json") << "{}";
  CHECK(code(cat({"run", input.string(), "--out", (dir / "again").string()}, kTinyLevelSet)) == 73);
  CHECK(code(cat({"run", input.string(), "--out", (dir / "again").string(), "--force"}, kTinyLevelSet)) == 0);
  CHECK(!fs::exists(beside / "command.json"));
}
