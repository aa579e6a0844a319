#pragma once
// Numbers in prose that come from the program. A Markdown file (a study's
// findings.md, the README) marks each number it quotes with where it comes
// from, in HTML comments that do not show when the file is rendered:
//
//   set 9 collects <!--= pm(summary.csv[point=p002].B) ; .1 -->89.7 ± 8.4<!--/--> blocks
//
// The text between `<!--= EXPR [; FORMAT] -->` and the next `<!--/-->` is the
// value. `render_prose` recomputes every value from the files it names, so a
// file can be refreshed after a rerun, and a check (`waggle prose --check`,
// run by the test suite on README.md and results/) fails when a quoted number
// no longer agrees with its source. A marker inside Markdown code (a fenced
// block or an inline `span`) is an example and is left alone.
//
// EXPR is arithmetic (+ - * /, parentheses, unary minus, decimal numbers) over
//   FILE[KEY=VALUE,...].COLUMN   one cell of a CSV file (path relative to the
//                                Markdown file's folder; rows whose KEY
//                                columns equal the VALUEs, a VALUE ending
//                                in '*' matching every value it begins;
//                                KEY!=VALUE for the rows it does not match;
//                                exactly one row must match)
//   min(REF) max(REF) sum(REF) mean(REF) count(REF)
//                                over every matching row (at least one)
//   pm(FILE[...].NAME)           only as the whole EXPR: NAME_mean, then
//                                " ± " and NAME_ci_high - NAME_mean (the
//                                half-width of the interval a summary wrote)
// FORMAT (after ';', which unlike '|' is safe inside a Markdown table):
// `.N` (N decimals), `,.N` (thousands separated by commas), `%.N`
// (times 100, N decimals, then "%"); without one, core::format_number.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace waggle::analysis {

// A malformed marker or expression, or a reference that does not resolve;
// what() starts with "<file>:<line>: ".
struct ProseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One marked value of a file: where it is, what it says now, what its source
// gives.
struct ProseValue {
  int line = 0;
  std::string expression;  // as written between "<!--=" and "-->"
  std::string found;
  std::string expected;
};

struct ProseResult {
  std::string text;                // the file with every value recomputed
  std::vector<ProseValue> values;  // in order of appearance
};

// `text` is the content of the Markdown file at `path` (references resolve
// against path's folder).
ProseResult render_prose(const std::string& text, const std::filesystem::path& path);

}  // namespace waggle::analysis
