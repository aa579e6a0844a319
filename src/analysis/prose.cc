// Over 400 lines on purpose: the marker scanner and the small expression
// language it evaluates are one feature with one header and one test file;
// the Evaluator class is most of it.

#include "analysis/prose.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "core/number.h"
#include "core/text.h"
#include "experiment/output.h"

namespace waggle::analysis {

using experiment::OutputError;
using experiment::parse_double_field;
using experiment::read_csv_file;
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kOpen = "<!--=";
constexpr std::string_view kOpenEnd = "-->";
constexpr std::string_view kClose = "<!--/-->";

struct Format {
  enum class Kind { kShortest, kFixed, kGrouped, kPercent } kind = Kind::kShortest;
  int decimals = 0;
};

// A loaded CSV: its header and rows.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    for (std::size_t k = 0; k < header.size(); ++k) {
      if (header[k] == name) return static_cast<int>(k);
    }
    return -1;
  }
};

// One value's evaluation: the expression, its Markdown file, and the tables
// read so far (shared by every value of the file).
class Evaluator {
 public:
  Evaluator(std::string_view expr, const fs::path& dir, std::map<std::string, Table>& tables, std::string where)
      : s_(expr), dir_(dir), tables_(tables), where_(std::move(where)) {}

  double expression() {
    const double v = sum();
    skip();
    if (pos_ != s_.size()) fail("unexpected '" + std::string(s_.substr(pos_)) + "'");
    return v;
  }

  // pm(FILE[...].NAME): the mean and the interval's half-width.
  std::pair<double, double> plus_minus() {
    Ref r = reference();
    skip();
    if (pos_ != s_.size()) fail("pm() takes one reference, FILE[KEY=VALUE].NAME");
    const std::string name = r.column;
    r.column = name + "_mean";
    const double mean = single(r);
    r.column = name + "_ci_high";
    return {mean, single(r) - mean};
  }

  [[noreturn]] void fail(const std::string& what) const { throw ProseError(where_ + ": " + what); }

 private:
  struct Cond {
    std::string key;
    std::string value;
    bool negate = false;  // KEY!=VALUE
  };
  struct Ref {
    std::string file;
    std::vector<Cond> select;
    std::string column;
  };

  void skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool take(char c) {
    skip();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!take(c)) fail(std::string("expected '") + c + "' at '" + std::string(s_.substr(pos_)) + "'");
  }

  double sum() {
    double v = product();
    for (;;) {
      if (take('+')) v += product();
      else if (take('-')) v -= product();
      else return v;
    }
  }
  double product() {
    double v = factor();
    for (;;) {
      if (take('*')) v *= factor();
      else if (take('/')) v /= factor();
      else return v;
    }
  }
  double factor() {
    skip();
    if (take('(')) {
      const double v = sum();
      expect(')');
      return v;
    }
    if (take('-')) return -factor();
    if (pos_ >= s_.size()) fail("the expression ends early");
    if (std::isdigit(static_cast<unsigned char>(s_[pos_]))) {
      std::size_t end = pos_;
      while (end < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[end])) || s_[end] == '.')) ++end;
      const std::string number(s_.substr(pos_, end - pos_));
      pos_ = end;
      try {
        return parse_double_field(number, where_);
      } catch (const OutputError& e) {
        fail(e.what());
      }
    }
    const std::size_t start = pos_;
    const std::string word = path_word();
    skip();
    if (pos_ < s_.size() && s_[pos_] == '(') {
      ++pos_;
      const Ref r = reference();
      expect(')');
      return aggregate(word, r);
    }
    pos_ = start;
    return single(reference());
  }

  std::string path_word() {
    const std::size_t start = pos_;
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '/' || c == '-') ++pos_;
      else break;
    }
    if (pos_ == start) fail("expected a number, a reference FILE[KEY=VALUE].COLUMN or a function at '" +
                            std::string(s_.substr(pos_)) + "'");
    return std::string(s_.substr(start, pos_ - start));
  }

  Ref reference() {
    skip();
    Ref r;
    r.file = path_word();
    expect('[');
    const std::size_t close = s_.find(']', pos_);
    if (close == std::string_view::npos) fail("'[' without ']' after " + r.file);
    const std::string_view inside = s_.substr(pos_, close - pos_);
    pos_ = close + 1;
    std::size_t a = 0;
    while (a < inside.size()) {
      std::size_t b = inside.find(',', a);
      if (b == std::string_view::npos) b = inside.size();
      const std::string_view item = inside.substr(a, b - a);
      const auto eq = item.find('=');
      if (eq == std::string_view::npos) {
        std::string what(1, '\'');
        what.append(item);
        what += "' in ";
        what += r.file;
        what += "[...] is not KEY=VALUE";
        fail(what);
      }
      const bool negate = eq > 0 && item[eq - 1] == '!';
      r.select.push_back(Cond{std::string(core::trim(item.substr(0, negate ? eq - 1 : eq))),
                              std::string(core::trim(item.substr(eq + 1))), negate});
      a = b + 1;
    }
    expect('.');
    const std::size_t start = pos_;
    while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_')) ++pos_;
    r.column = std::string(s_.substr(start, pos_ - start));
    if (r.column.empty()) fail("expected a column name after " + r.file + "[...].");
    return r;
  }

  const Table& table(const std::string& file) {
    const std::string path = (dir_ / file).lexically_normal().string();
    auto it = tables_.find(path);
    if (it != tables_.end()) return it->second;
    Table t;
    try {
      std::vector<std::vector<std::string>> rows = read_csv_file(path);
      if (rows.empty()) fail(file + " is empty");
      t.header = std::move(rows.front());
      t.rows.assign(std::make_move_iterator(rows.begin() + 1), std::make_move_iterator(rows.end()));
    } catch (const OutputError& e) {
      fail(e.what());
    }
    return tables_.emplace(path, std::move(t)).first->second;
  }

  std::vector<double> values(const Ref& r) {
    const Table& t = table(r.file);
    const int col = t.column(r.column);
    if (col < 0) fail(r.file + " has no column '" + r.column + "'");
    std::vector<int> columns;  // of r.select's keys
    for (const Cond& k : r.select) {
      const int c = t.column(k.key);
      if (c < 0) fail(r.file + " has no column '" + k.key + "'");
      columns.push_back(c);
    }
    std::vector<double> out;
    for (const auto& row : t.rows) {
      bool match = true;
      for (std::size_t k = 0; k < columns.size(); ++k) {
        const int c = columns[k];
        const std::string& v = r.select[k].value;
        if (!match || static_cast<std::size_t>(c) >= row.size()) {
          match = false;
          break;
        }
        // A VALUE ending in '*' matches every value it begins ("set*").
        const bool prefix = !v.empty() && v.back() == '*';
        const bool equal = prefix ? row[c].compare(0, v.size() - 1, v, 0, v.size() - 1) == 0 &&
                                        row[c].size() >= v.size() - 1
                                  : row[c] == v;
        match = equal != r.select[k].negate;
      }
      if (!match) continue;
      if (static_cast<std::size_t>(col) >= row.size()) fail(r.file + ": a matching row has no '" + r.column + "'");
      try {
        out.push_back(parse_double_field(row[col], where_ + ": " + r.file + "." + r.column));
      } catch (const OutputError& e) {
        fail(e.what());
      }
    }
    if (out.empty()) fail("no row of " + r.file + " matches [" + describe(r) + "]");
    return out;
  }

  static std::string describe(const Ref& r) {
    std::string d;
    for (const Cond& k : r.select) {
      if (!d.empty()) d += ',';
      d += k.key;
      d += k.negate ? "!=" : "=";
      d += k.value;
    }
    return d;
  }

  double single(const Ref& r) {
    const std::vector<double> v = values(r);
    if (v.size() != 1) {
      fail(std::to_string(v.size()) + " rows of " + r.file + " match [" + describe(r) +
           "]; select one, or use min, max, sum, mean or count");
    }
    return v.front();
  }

  double aggregate(const std::string& fn, const Ref& r) {
    if (fn == "pm") fail("pm() must be the whole expression");
    if (fn != "min" && fn != "max" && fn != "sum" && fn != "mean" && fn != "count") {
      fail("unknown function '" + fn + "' (min, max, sum, mean, count, pm)");
    }
    const std::vector<double> v = values(r);
    double acc = 0;
    if (fn == "min" || fn == "max") {
      acc = v.front();
      for (double x : v) acc = fn == "min" ? std::fmin(acc, x) : std::fmax(acc, x);
      return acc;
    }
    for (double x : v) acc += x;
    if (fn == "sum") return acc;
    if (fn == "mean") return acc / static_cast<double>(v.size());
    return static_cast<double>(v.size());  // count
  }

  std::string_view s_;
  std::size_t pos_ = 0;
  fs::path dir_;
  std::map<std::string, Table>& tables_;
  std::string where_;
};

Format parse_format(const std::string& text, const std::string& where) {
  Format f;
  std::string t = core::trim(text);
  if (t.empty()) return f;
  std::size_t at = 0;
  if (t[0] == ',') {
    f.kind = Format::Kind::kGrouped;
    at = 1;
  } else if (t[0] == '%') {
    f.kind = Format::Kind::kPercent;
    at = 1;
  } else {
    f.kind = Format::Kind::kFixed;
  }
  if (at >= t.size() || t[at] != '.' || at + 1 >= t.size() || t.size() - at - 1 > 2) {
    throw ProseError(where + ": format '" + t + "' is not .N, ,.N or %.N");
  }
  for (std::size_t k = at + 1; k < t.size(); ++k) {
    if (!std::isdigit(static_cast<unsigned char>(t[k]))) {
      throw ProseError(where + ": format '" + t + "' is not .N, ,.N or %.N");
    }
  }
  f.decimals = std::stoi(t.substr(at + 1));
  return f;
}

std::string format_value(double v, const Format& f) {
  if (f.kind == Format::Kind::kShortest || !std::isfinite(v)) return core::format_number(v);
  if (f.kind == Format::Kind::kPercent) v *= 100;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", f.decimals, v);
  std::string s = buf;
  // A value that rounds to zero is written without a sign.
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  if (f.kind == Format::Kind::kGrouped) {
    const std::size_t sign = s[0] == '-' ? 1 : 0;
    std::size_t point = s.find('.');
    if (point == std::string::npos) point = s.size();
    std::string grouped = s.substr(0, sign);
    for (std::size_t k = sign; k < point; ++k) {
      if (k > sign && (point - k) % 3 == 0) grouped += ',';
      grouped += s[k];
    }
    grouped.append(s, point, std::string::npos);
    s = std::move(grouped);
  }
  if (f.kind == Format::Kind::kPercent) s += "%";
  return s;
}

// The [begin, end) spans of Markdown code: fenced blocks (from a line that
// starts with ``` to the next such line) and inline spans (a run of n
// backticks to the next run of exactly n). A marker written there is an
// example, not a value.
std::vector<std::pair<std::size_t, std::size_t>> code_spans(const std::string& text) {
  std::vector<std::pair<std::size_t, std::size_t>> spans;
  std::size_t k = 0;
  auto at_line_start = [&](std::size_t i) { return i == 0 || text[i - 1] == '\n'; };
  while (k < text.size()) {
    if (text[k] != '`') {
      ++k;
      continue;
    }
    if (at_line_start(k) && text.compare(k, 3, "```") == 0) {
      std::size_t end = text.find("\n```", k + 3);
      end = end == std::string::npos ? text.size() : end + 4;
      spans.emplace_back(k, end);
      k = end;
      continue;
    }
    std::size_t n = 0;
    while (k + n < text.size() && text[k + n] == '`') ++n;
    std::size_t search = k + n, close = std::string::npos;
    while ((search = text.find(std::string(n, '`'), search)) != std::string::npos) {
      std::size_t m = 0;
      while (search + m < text.size() && text[search + m] == '`') ++m;
      if (m == n) {
        close = search;
        break;
      }
      search += m;
    }
    if (close == std::string::npos) {
      k += n;
      continue;
    }
    spans.emplace_back(k, close + n);
    k = close + n;
  }
  return spans;
}

}  // namespace

ProseResult render_prose(const std::string& text, const fs::path& path) {
  ProseResult out;
  std::map<std::string, Table> tables;
  const fs::path dir = path.parent_path();
  const auto code = code_spans(text);
  auto in_code = [&](std::size_t pos) {
    for (const auto& [a, b] : code) {
      if (pos >= a && pos < b) return true;
    }
    return false;
  };
  std::size_t at = 0, search = 0;
  int line = 1;
  std::size_t line_counted_to = 0;
  while (at < text.size()) {
    const std::size_t open = text.find(kOpen, search);
    if (open == std::string::npos) break;
    if (in_code(open)) {
      search = open + kOpen.size();
      continue;
    }
    for (; line_counted_to < open; ++line_counted_to) line += text[line_counted_to] == '\n';
    const std::string where = path.string() + ":" + std::to_string(line);
    const std::size_t open_end = text.find(kOpenEnd, open + kOpen.size());
    if (open_end == std::string::npos) throw ProseError(where + ": '<!--=' without '-->'");
    const std::size_t value_at = open_end + kOpenEnd.size();
    const std::size_t close = text.find(kClose, value_at);
    const std::size_t next_open = text.find(kOpen, value_at);
    if (close == std::string::npos || (next_open != std::string::npos && next_open < close)) {
      throw ProseError(where + ": a marked value without its '<!--/-->'");
    }
    const std::string marker(text.substr(open + kOpen.size(), open_end - open - kOpen.size()));
    // The format follows the last ';' (an expression has none; '|' would
    // split a Markdown table's cell).
    const std::size_t bar = marker.rfind(';');
    const std::string expr = core::trim(marker.substr(0, bar == std::string::npos ? marker.size() : bar));
    const Format format = parse_format(bar == std::string::npos ? "" : marker.substr(bar + 1), where);
    if (expr.empty()) throw ProseError(where + ": an empty expression");

    ProseValue v;
    v.line = line;
    v.expression = core::trim(marker);
    v.found = text.substr(value_at, close - value_at);
    if (expr.rfind("pm(", 0) == 0 && expr.back() == ')') {
      Evaluator e(std::string_view(expr).substr(3, expr.size() - 4), dir, tables, where);
      const auto [mean, half] = e.plus_minus();
      v.expected = format_value(mean, format) + " ± " + format_value(half, format);
    } else {
      Evaluator e(expr, dir, tables, where);
      v.expected = format_value(e.expression(), format);
    }
    out.text.append(text, at, value_at - at);
    out.text += v.expected;
    out.text += kClose;
    at = search = close + kClose.size();
    out.values.push_back(std::move(v));
  }
  out.text.append(text, at, std::string::npos);
  return out;
}

}  // namespace waggle::analysis
