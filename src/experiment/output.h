#pragma once
// Output helpers: files are written to a temporary name in the same folder and
// renamed when complete, so an interrupted run never leaves a half-written
// file that looks whole. Failures throw OutputError naming the path.

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/stats.h"

namespace waggle::experiment {

struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Writes `content` to `path` atomically: to a temporary name in the same
// folder that is unique across hosts and processes (`<name>.tmp.<host>.<pid>.<random>`,
// created exclusively), flushed to disk (fsync), then renamed over `path`, and
// the folder synced so that the rename itself survives a crash. Readers on a
// shared file system see the old file or the whole new one, never a part.
// Creates parent folders.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

// The whole content of the file at `path`, or nullopt when it cannot be opened.
std::optional<std::string> read_file(const std::filesystem::path& path);

// "<host>.<pid>.<random hex>": a name part no other process, here or on
// another host sharing the file system, is using.
std::string unique_name_part();

// Every output folder waggle makes holds this file; `--force` replaces only
// folders that hold it. Its one line says what made the folder.
inline constexpr const char* kOutputMarker = ".waggle-output";
bool has_output_marker(const std::filesystem::path& dir);
// Writes the marker: "<made_by> output (waggle <version>, commit <commit>) ...".
void write_output_marker(const std::filesystem::path& dir, std::string_view made_by);

// Throws OutputError (naming `dir` and why) unless `--force` may delete what
// `dir` holds: it must be a folder waggle made (it holds the marker), must not
// be or contain the current folder, and must not be or contain any of
// `inputs` (the scenario, suite, sweep and base files the command reads).
// Paths are compared after std::filesystem::weakly_canonical.
void check_replaceable(const std::filesystem::path& dir, const std::vector<std::string>& inputs);

// Removes everything in `dir` but the marker (for a marked folder that is
// reused in place; call check_replaceable first). Throws OutputError.
void clear_output_dir(const std::filesystem::path& dir);

// An output folder for one command.
//
// open() refuses what the command must not write into or replace, then:
//  - `dir` missing or empty: creates it with the marker and writes there;
//  - `dir` holds files: without `force`, refuses; with `force`, and only when
//    check_replaceable passes, creates a staging folder beside it
//    (".<name>.waggle-staging.<host>.<pid>.<random>") holding the marker, and
//    the command writes there while the old results stay as they were.
// commit() swaps the staging folder in (one atomic exchange where the file
// system offers it, otherwise rename the old aside, rename the new in) and
// removes the old results. Destroyed without commit() (the command failed or
// threw), the staging folder is removed and `dir` is untouched.
class OutputDir {
 public:
  // Throws OutputError naming the folder and why.
  static OutputDir open(const std::filesystem::path& dir, bool force, const std::vector<std::string>& inputs,
                        std::string_view made_by = "waggle");
  OutputDir(OutputDir&& other) noexcept;
  OutputDir& operator=(OutputDir&&) = delete;
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  ~OutputDir();

  // Where the command writes: the staging folder, or `dir` itself.
  const std::filesystem::path& path() const { return staging_.empty() ? target_ : staging_; }
  // The folder the results end up in.
  const std::filesystem::path& target() const { return target_; }
  bool staging() const { return !staging_.empty(); }
  // Puts the results written to path() in place as target(). Throws
  // OutputError if the swap fails; the new results are then kept in the
  // staging folder, named in the message.
  void commit();

 private:
  OutputDir() = default;
  std::filesystem::path target_;
  std::filesystem::path staging_;
  bool done_ = false;  // committed, or kept after a failed commit
};

// Runs gnuplot on `script` (a file in `dir`, whose `set output` reads the
// gnuplot variable `outfile` when it is set, as gnuplot_output_lines() writes
// it), drawing to a temporary name that is renamed to `output` when gnuplot
// succeeds and removed when it fails. Returns an error text, or nullopt.
std::optional<std::string> run_gnuplot(const std::filesystem::path& dir, const std::string& script,
                                       const std::string& output);
// The script lines that choose the output file: `output` unless the caller
// (run_gnuplot) sets `outfile`, so the scripts can still be run by hand.
std::string gnuplot_output_lines(const std::string& output);
// True when gnuplot can be run.
bool have_gnuplot();

// A number as CSV text: core::format_number (NaN as "nan").
std::string csv_number(double v);
// A JSON string (nlohmann-json): ill-formed UTF-8 becomes U+FFFD.
std::string json_string(std::string_view s);

// "12.35" with `digits` decimals; "NaN" for NaN.
std::string fixed(double v, int digits);
// "mean ± half-width" of a summary (just the mean when n < 2; "NaN" when n == 0).
std::string mean_ci(const core::Summary& s, int digits);
// Quoted for a POSIX shell ('...'), and for gnuplot ('...' with '' inside).
std::string shell_quote(std::string_view s);
std::string gnuplot_quote(std::string_view s);
// Leading and trailing white space removed.
std::string trim(std::string_view s);

// A whole field of a file waggle wrote, read back as a number: decimal, as
// csv_number writes it ("nan", "inf" and "-inf" too, for the double). Throws
// OutputError "<where>: '<field>' is not a number" for anything else (an
// empty field, trailing text, out of range), so a damaged file is an error,
// never a zero. `where` names the file and line.
double parse_double_field(std::string_view field, const std::string& where);
std::int64_t parse_int_field(std::string_view field, const std::string& where);
std::uint64_t parse_uint_field(std::string_view field, const std::string& where);

// CSV (RFC 4180): a field quoted when it holds a comma, quote or line break;
// a text parsed into rows of fields (quoted line breaks kept, CRLF read as
// LF, empty lines skipped), so csv_parse reads back whatever csv_quote
// wrote; a whole file read the same way (OutputError if it cannot be read).
std::string csv_quote(const std::string& field);
std::vector<std::vector<std::string>> csv_parse(std::string_view text);
std::vector<std::vector<std::string>> read_csv_file(const std::filesystem::path& path);

}  // namespace waggle::experiment
