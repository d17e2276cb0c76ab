#pragma once
// Shared pieces of the mesh readers and writers: one-line errors "<file>: <where>: <problem>", a line and
// token scanner for the text formats, number parsing that rejects partial matches, and block-buffered output.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "foliate/core/errors.hpp"
#include "foliate/core/little_endian.hpp"
#include "foliate/mesh/surface_mesh.hpp"

namespace foliate::detail {

// ---------------------------------------------------------------------------------------------------------
// Errors: one line, "<file>: <where>: <problem>".

inline std::string printable(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 40)) out += (c >= 32 && c < 127) ? c : '?';
  if (s.size() > 40) out += "...";
  return out;
}

[[noreturn]] inline void fail(const std::filesystem::path& path, const std::string& where, const std::string& what) {
  throw InvalidInput(path.string() + ": " + (where.empty() ? "" : where + ": ") + what);
}

inline std::string at_line(long line) { return "line " + std::to_string(line); }

/// A byte count a header implies, for a message. It is computed in long double because counts near the top
/// of long long overflow every integer type, and converting such a value to one is undefined.
inline std::string byte_count(long double n) {
  if (n < 1e18L) return std::to_string((unsigned long long)n);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3Le", n);
  return buf;
}

/// A number read as a double (an index, a count), for a message: the shortest decimal that reads back.
inline std::string number_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// ---------------------------------------------------------------------------------------------------------
// Text scanning: lines with '#' comments removed, split on blanks.

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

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

inline bool parse_double(std::string_view tok, double& v) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  return r.ec == std::errc() && r.ptr == tok.data() + tok.size();
}

inline bool parse_int(std::string_view tok, long long& v) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  return r.ec == std::errc() && r.ptr == tok.data() + tok.size();
}

/// Three finite coordinates from the front of `tokens`; `what` names the item for the message.
inline Vec3 read_point(Tokens& tokens, const std::filesystem::path& path, const std::string& where, const std::string& what) {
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

inline void add_fan(std::vector<Face>& faces, const std::vector<int>& poly) {
  for (std::size_t i = 1; i + 1 < poly.size(); ++i) faces.push_back({poly[0], poly[i], poly[i + 1]});
}

inline std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

// ---------------------------------------------------------------------------------------------------------
// Writing.

inline void append_number(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

inline void append_int(std::string& out, long long v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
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

}  // namespace foliate::detail
