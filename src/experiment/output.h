#pragma once
// Output helpers: files are written to a temporary name in the same folder and
// renamed when complete, so an interrupted run never leaves a half-written
// file that looks whole. Failures throw OutputError naming the path.

#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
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

// The marker also lists, one "owns: NAME" line each, the names at the folder's
// top level that waggle wrote there (record_output_names). A file or folder
// beside them that the list does not name is the user's, and `--force` refuses
// to delete it (check_replaceable). A marker written before these lists
// existed lists nothing, and such a folder is replaced whole as before.
//
// Adds to dir's marker every name now at its top level (but the marker).
void record_output_names(const std::filesystem::path& dir);
// Adds `names` to dir's marker (names a command will write, declared before it
// writes them: a sweep's runs/, a paper's journal).
void add_output_names(const std::filesystem::path& dir, const std::vector<std::string>& names);

// Throws OutputError (naming `dir` and why) unless `--force` may delete what
// `dir` holds: it must be a folder waggle made (it holds the marker), must not
// be or contain the current folder, must not be or contain any of `inputs`
// (the scenario, suite, sweep and base files the command reads), and must hold
// nothing at its top level that its marker does not list as waggle's (when
// the marker lists names). Paths are compared after
// std::filesystem::weakly_canonical.
void check_replaceable(const std::filesystem::path& dir, const std::vector<std::string>& inputs);

// The rule for a single file a command writes (view --export, emulate --stats,
// --pcap and --trace, claims --out), checked before the command runs:
//  - never one of `inputs` (the same file under any name: fs::equivalent), and
//    never a folder, a FIFO or a device;
//  - an existing file only when `force`, or when `ours` says the command
//    wrote it before (a page waggle exported, a table waggle claims wrote);
//  - in a folder that accepts a new file (probed with a file created there
//    exclusively and removed), when that folder exists.
// Throws OutputError "<option>: <path> ..." naming what is wrong.
struct OutputFileRule {
  bool force = false;
  // What to tell a user whose existing file is refused (default: use --force).
  std::string refusal = "use --force to replace it, or another name";
  // Null: an existing file is replaced only with `force`.
  std::function<bool(const std::filesystem::path&)> ours;
};
void check_output_file(std::string_view option, const std::filesystem::path& path,
                       const std::vector<std::string>& inputs, const OutputFileRule& rule);
// Removes the staging folders (".<name>.waggle-staging.<host>.<pid>.*")
// that a process of this host left beside `dir` when it died without
// cleaning up (its pid no longer runs). Called by OutputDir::open.
void remove_dead_staging(const std::filesystem::path& dir);
// Throws OutputError when two of a command's outputs (option, path) name the
// same file.
void check_distinct_outputs(const std::vector<std::pair<std::string, std::filesystem::path>>& outputs);
// True when the file at `path` begins (in its first 64 KiB) with a line or
// holds a text that `needle` gives: the signature of a file waggle wrote.
bool file_holds(const std::filesystem::path& path, std::string_view needle);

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
// While it lives, an OutputDir holds an advisory lock (flock) on `dir`: a
// second command opening the same folder is refused at once, naming it, and
// the lock goes with the process however it ends.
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
  int lock_fd_ = -1;   // the folder, flock'ed while this object lives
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

// A JSON string (nlohmann-json): ill-formed UTF-8 becomes U+FFFD.
std::string json_string(std::string_view s);

// "12.35" with `digits` decimals; "NaN" for NaN.
std::string fixed(double v, int digits);
// "mean ± half-width" of a summary (just the mean when n < 2; "NaN" when n == 0).
std::string mean_ci(const core::Summary& s, int digits);
// Quoted for a POSIX shell ('...'), and for gnuplot ('...' with '' inside).
std::string shell_quote(std::string_view s);
std::string gnuplot_quote(std::string_view s);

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
