#pragma once
// One table per backend's options (visit_options in fem/fem_backend.hpp and levelset/levelset_backend.hpp).
// Each entry names the option once; the same table gives the CLI flags (apps/foliate/backend_flags.cpp), the
// range checks (check_option_table), the report's option values (option_table_values) and the docs' option
// lists (tests/flow/test_option_table.cpp checks that docs/cli.md names every flag).
//
// A table is a function template `visit_options(Options& o, V&& v)` that calls, for every option,
//   v(spec, o.member)               for a number or a bool, checked against spec.range;
//   v(spec, o.member, choices)      for an enumeration, with its names for the CLI.
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <type_traits>
#include <string>
#include <utility>
#include <vector>

#include "foliate/core/errors.hpp"

namespace foliate {

/// An interval of allowed values; open ends exclude their bound.
struct OptionRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static OptionRange any() { return {}; }
  static OptionRange positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static OptionRange at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static OptionRange open(double lo, double hi) { return {lo, hi, true, true}; }
  static OptionRange closed(double lo, double hi) { return {lo, hi, false, false}; }

  bool contains(double v) const {
    return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};

struct OptionSpec {
  const char* key;   ///< the options struct's name for it, and its key in report.json's options
  const char* flag;  ///< the command-line flag, e.g. "--fem-eps1"
  const char* help;  ///< one line of --help
  OptionRange range = OptionRange::any();
  const char* why = "";  ///< said after a range violation, e.g. "(Mesh_3 terminates only up to 30)"
};

template <class E>
using OptionChoices = std::vector<std::pair<const char*, E>>;

namespace detail {

inline std::string range_text(const OptionRange& r) {
  std::ostringstream s;
  const bool lo = std::isfinite(r.lo), hi = std::isfinite(r.hi);
  if (lo && !hi) {
    s << (r.lo_open ? "greater than " : "at least ") << r.lo;
  } else {
    s << "in " << (r.lo_open ? '(' : '[') << r.lo << ", " << r.hi << (r.hi_open ? ')' : ']');
  }
  return s.str();
}

/// Throws UsageError "<backend>: <key> = <value> must be <range> <why>" for the first value out of range.
struct OptionChecker {
  const char* backend;
  template <class T>
  void operator()(const OptionSpec& spec, const T& value) const {
    if constexpr (!std::is_same_v<T, bool>) {
      if (!spec.range.contains(double(value))) {
        std::ostringstream s;
        s << backend << ": " << spec.key << " = " << value << " must be " << range_text(spec.range);
        if (*spec.why) s << ' ' << spec.why;
        throw UsageError(s.str());
      }
    }
  }
  template <class E>
  void operator()(const OptionSpec&, const E&, const OptionChoices<E>&) const {}
};

/// Collects every option as a number (bool 0/1, an enumeration its integer value).
struct OptionCollector {
  std::map<std::string, double> values;
  template <class T>
  void operator()(const OptionSpec& spec, const T& value) {
    values[spec.key] = double(value);
  }
  template <class E>
  void operator()(const OptionSpec& spec, const E& value, const OptionChoices<E>&) {
    values[spec.key] = double(static_cast<int>(value));
  }
};

}  // namespace detail

/// Checks every entry of `options`' table against its range (UsageError naming `backend` and the option).
template <class Options>
void check_option_table(const char* backend, const Options& options) {
  visit_options(options, detail::OptionChecker{backend});
}

/// Every option of `options`' table by its key, as report.json's options.<backend> lists them.
template <class Options>
std::map<std::string, double> option_table_values(const Options& options) {
  detail::OptionCollector c;
  visit_options(options, c);
  return std::move(c.values);
}

}  // namespace foliate
