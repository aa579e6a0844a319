#pragma once
// Output helpers: files are written to a temporary name in the same folder and
// renamed when complete, so an interrupted run never leaves a half-written
// file that looks whole. Failures throw OutputError naming the path.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/stats.h"

namespace waggle::experiment {

struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Writes `content` to `path` atomically (temp file + rename). Creates parent folders.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

// Makes `dir` ready for a fresh set of outputs: refuses an existing non-empty
// folder unless `force`, in which case the folder's previous contents are removed.
// Checks that the folder is writable. Throws OutputError.
void prepare_output_dir(const std::filesystem::path& dir, bool force);

// A number as CSV/JSON text: shortest round-trip form; NaN as "nan" in CSV.
std::string csv_number(double v);
// JSON: NaN and infinities become null.
std::string json_number(double v);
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

// CSV field quoting (RFC 4180), line splitting, and a whole file read into
// rows of fields (empty lines skipped; OutputError if it cannot be read).
std::string csv_quote(const std::string& field);
std::vector<std::string> csv_split(const std::string& line);
std::vector<std::vector<std::string>> read_csv_file(const std::filesystem::path& path);

// Minimal JSON object builder (keys kept in insertion order).
class JsonObject {
 public:
  JsonObject& add(std::string_view key, double v);
  JsonObject& add_int(std::string_view key, long long v);
  JsonObject& add(std::string_view key, std::string_view v);
  JsonObject& add_raw(std::string_view key, std::string_view json);
  std::string str(int indent = 0) const;

 private:
  std::vector<std::pair<std::string, std::string>> fields_;
};

}  // namespace waggle::experiment
