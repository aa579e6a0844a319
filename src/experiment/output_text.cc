// The text side of experiment/output.h: number fields read with checks,
// number and interval formatting, quoting for shells, gnuplot and CSV, and
// the CSV reader that reads back what csv_quote writes.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/number.h"
#include "experiment/output.h"

namespace waggle::experiment {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void not_a_number(std::string_view field, const std::string& where, const char* kind) {
  throw OutputError(where + ": '" + std::string(field) + "' is not " + kind);
}

template <typename T>
T parse_field(std::string_view field, const std::string& where, const char* kind) {
  T v{};
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, v);
  if (field.empty() || ec != std::errc() || ptr != end) not_a_number(field, where, kind);
  return v;
}

}  // namespace

double parse_double_field(std::string_view field, const std::string& where) {
  return parse_field<double>(field, where, "a number");
}

std::int64_t parse_int_field(std::string_view field, const std::string& where) {
  return parse_field<std::int64_t>(field, where, "an integer");
}

std::uint64_t parse_uint_field(std::string_view field, const std::string& where) {
  return parse_field<std::uint64_t>(field, where, "a non-negative integer");
}

// Valid UTF-8 is copied; every ill-formed sequence becomes U+FFFD (nlohmann's
// replace handler: one per maximal ill-formed subpart), so the output is
// always valid JSON whatever bytes a scenario file holds.
std::string json_string(std::string_view s) {
  return nlohmann::json(std::string(s)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string fixed(double v, int digits) {
  if (std::isnan(v)) return "NaN";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string mean_ci(const core::Summary& s, int digits) {
  if (s.n == 0) return "NaN";
  if (s.n < 2) return fixed(s.mean, digits);
  return fixed(s.mean, digits) + " ± " + fixed(s.half_width, digits);
}

std::string shell_quote(std::string_view s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

std::string gnuplot_quote(std::string_view s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else out += c;
  }
  return out + "'";
}

std::string csv_quote(const std::string& f) {
  if (f.find_first_of(",\"\n\r") == std::string::npos) return f;
  std::string out = "\"";
  for (char c : f) {
    if (c == '"') out += "\"\"";
    else out += c;
  }
  return out + "\"";
}

std::vector<std::vector<std::string>> csv_parse(std::string_view text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string cur;
  bool quoted = false;
  bool any = false;  // the current row has a field or a character
  auto end_row = [&] {
    if (any) {
      row.push_back(std::move(cur));
      rows.push_back(std::move(row));
    }
    row.clear();
    cur.clear();
    any = false;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;  // a newline inside quotes is part of the field
      }
      continue;
    }
    if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      row.push_back(std::move(cur));
      cur.clear();
      any = true;
    } else if (c == '\n') {
      end_row();
    } else if (c != '\r') {
      cur += c;
      any = true;
    }
  }
  end_row();
  return rows;
}

std::vector<std::vector<std::string>> read_csv_file(const fs::path& path) {
  const std::optional<std::string> text = read_file(path);
  if (!text) throw OutputError("cannot read '" + path.string() + "'");
  return csv_parse(*text);
}

}  // namespace waggle::experiment
