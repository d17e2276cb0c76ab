// The backends' option tables (flow/option_table.hpp) against what they promise: every default lies in its
// range, a value just outside is refused by the backend's own check, every flag is documented with its default.
#include <cctype>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "foliate/fem/fem_backend.hpp"
#include "foliate/flow/driver.hpp"
#include "foliate/levelset/levelset_backend.hpp"
#include "test_support.hpp"

using namespace foliate;

namespace {

struct Entry {
  std::string key, flag, default_text;
  OptionRange range;
  bool numeric = false;
};

/// The table as data, with each default printed as --help prints it.
struct Lister {
  std::vector<Entry> entries;
  template <class T>
  void operator()(const OptionSpec& s, const T& v) {
    std::ostringstream text;
    text << v;
    entries.push_back({s.key, s.flag, text.str(), s.range, !std::is_same_v<T, bool>});
  }
  template <class E>
  void operator()(const OptionSpec& s, const E& v, const OptionChoices<E>& choices) {
    std::string name;
    for (const auto& [n, e] : choices)
      if (e == v) name = n;
    entries.push_back({s.key, s.flag, name, s.range, false});
  }
};

/// Sets the numeric option `key` of `o` just outside its range: below the lower bound (`upper` false) or above
/// the upper one (at an open bound); the nearest integer outside for an integral option.
struct Violator {
  std::string key;
  bool upper;
  template <class T>
  void operator()(const OptionSpec& s, T& v) const {
    if constexpr (!std::is_same_v<T, bool>) {
      if (key != s.key) return;
      const double bound = upper ? s.range.hi : s.range.lo;
      const bool open = upper ? s.range.hi_open : s.range.lo_open;
      const double side = upper ? 1.0 : -1.0;
      if constexpr (std::is_integral_v<T>) {
        v = T(open ? bound : bound + side);
      } else {
        v = open ? bound : bound + side * std::max(1.0, std::abs(bound)) * 1e-3;
      }
    }
  }
  template <class E>
  void operator()(const OptionSpec&, E&, const OptionChoices<E>&) const {}
};

std::string read_doc(const std::string& page) {
  std::ifstream in(std::filesystem::path(FOLIATE_SOURCE_DIR) / "docs" / page);
  REQUIRE(in);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Whether `row` states `value`: the text itself, or a number in the row equal to it (6e-7 for 6e-07), or for a
/// bool 1/0 as on/off.
bool row_states(const std::string& row, const Entry& e) {
  std::string lower = row;
  for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (lower.find(e.default_text) != std::string::npos) return true;
  if (!e.numeric) return (e.default_text == "1" && lower.find("on") != std::string::npos) ||
                        (e.default_text == "0" && lower.find("off") != std::string::npos);
  const double value = std::stod(e.default_text);
  const std::regex number(R"([-+]?[0-9]*\.?[0-9]+(e[-+]?[0-9]+)?)");
  for (auto it = std::sregex_iterator(lower.begin(), lower.end(), number); it != std::sregex_iterator(); ++it) {
    const double v = std::stod(it->str());
    // 1e-4: the docs print defaults to at most 4 significant digits (e.g. 2.0944 for 2 pi / 3).
    if (std::abs(v - value) <= 1e-4 * std::max(1.0, std::abs(value))) return true;
  }
  return false;
}

/// Every flag has a row in a table of `page` (a line starting with '|' naming it) that states its default.
void check_documented(const std::vector<Entry>& entries, const std::string& page) {
  const std::string doc = read_doc(page);
  for (const Entry& e : entries) {
    INFO(page << ": " << e.flag << " with default " << e.default_text);
    bool found = false;
    std::istringstream lines(doc);
    for (std::string line; std::getline(lines, line);) {
      const bool names_it = line.find("`" + e.flag + "`") != std::string::npos ||
                            line.find("`" + e.flag + " ") != std::string::npos;  // "`--time-budget S`"
      if (line.rfind("|", 0) != 0 || !names_it) continue;
      found = true;
      CHECK(row_states(line, e));
    }
    CHECK(found);
  }
}

template <class Options, class Make>
void check_table(const char* backend, const std::string& page, Make make) {
  Lister list;
  const Options defaults;
  visit_options(defaults, list);
  std::set<std::string> keys, flags;
  for (const Entry& e : list.entries) {
    CHECK(keys.insert(e.key).second);
    CHECK(flags.insert(e.flag).second);
  }
  // The report lists exactly the table's keys.
  const auto values = option_table_values(Options{});
  CHECK(values.size() == list.entries.size());
  REQUIRE_NOTHROW(check_option_table(backend, Options{}));
  for (const Entry& e : list.entries) {
    if (!e.numeric) continue;
    for (const bool upper : {false, true}) {
      const double bound = upper ? e.range.hi : e.range.lo;
      if (!std::isfinite(bound)) continue;
      Options o;
      visit_options(o, Violator{e.key, upper});
      INFO(backend << ": " << e.key << (upper ? " above " : " below ") << bound);
      CHECK_THROWS_AS(make(o), UsageError);
    }
  }
  check_documented(list.entries, page);
}

}  // namespace

namespace {

/// run_flow checks its options before it asks the backend for anything.
class UnusedBackend : public FlowBackend {
 public:
  std::string name() const override { return "unused"; }
  void initialize(const SurfaceMesh&, Interrupter&) override { throw SolverError("unused backend"); }
  void advance(double, double, Interrupter&) override {}
  void save() override {}
  void restore() override {}
  SurfaceMesh free_surface() const override { return {}; }
  const Stats& stats() const override { return stats_; }
  std::map<std::string, double> option_values() const override { return {}; }

 private:
  Stats stats_;
};

}  // namespace

TEST_CASE("flow options: defaults in range, out-of-range refused, every flag documented", "[flow]") {
  check_table<FlowOptions>("flow", "cli.md", [](const FlowOptions& o) {
    UnusedBackend b;
    Interrupter never;
    return run_flow(b, SurfaceMesh{}, o, never);
  });
}

TEST_CASE("FEM options: defaults in range, out-of-range refused, every flag documented", "[flow]") {
  check_table<FemOptions>("fem", "fem.md", [](const FemOptions& o) { return make_fem_backend(o); });
}

TEST_CASE("level-set options: defaults in range, out-of-range refused, every flag documented", "[flow]") {
  check_table<LevelSetOptions>("levelset", "levelset.md",
                               [](const LevelSetOptions& o) { return make_levelset_backend(o); });
}
