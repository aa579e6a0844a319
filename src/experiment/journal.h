#pragma once
// A journal of finished runs, so a long command that is interrupted (or
// killed) resumes where it stopped instead of starting over: `waggle paper`
// keeps one in <out>/.runs/ until its tables are written.
//
// One file per run, "<condition>.r<index>.run", holding the run's whole
// RunResult (every counter, every series row) and the fingerprint of what it
// computed (run_fingerprint: the resolved scenario and the seed). It is
// written to a temporary name and renamed, so a file that exists is whole; a
// file whose fingerprint differs from the run asked for (a changed scenario
// or seed) is not used, and the run is made again. A file that is not a whole
// record as written (edited, cut, another format: its checksum says so) is
// refused with its line and why, never used and never silently replaced.
//
// Text, one field per line, "name value..." (format version 3):
//   waggle-run 3
//   fingerprint <hex>
//   result <blocks> <inaccuracies> <performance> <events> <robot_ticks> <wall_seconds> <hash hex>
//   comm <the CommCounters fields, declaration order>
//   trips <the TripCounters fields, declaration order>
//   medium <the ten MediumCounters fields, declaration order> <stages>
//   stage <label> <lost>                 (one line per stage)
//   series <rows>
//   row <the IntervalRow fields, declaration order>   (one line per row)
//   check <FNV-1a 64 of every byte before this line, hex>
//   end
// Doubles are written in their shortest round-trip form, so a decoded result
// equals the encoded one bit for bit.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "experiment/output.h"
#include "experiment/runner.h"

namespace waggle::experiment {

std::string encode_run(const RunResult& r, std::string_view fingerprint);

// What a record holds: the run asked for, another run's (another
// fingerprint), or nothing usable: damaged, with the line (0: none) and why.
struct JournalEntry {
  enum class Kind { kUsable, kOtherRun, kDamaged };
  Kind kind = Kind::kDamaged;
  std::optional<RunResult> run;
  int line = 0;
  std::string why;
};
JournalEntry inspect_run(std::string_view text, std::string_view fingerprint);

// The result, or nullopt when `text` is not a whole, well-formed version-3
// record, or its fingerprint is not `fingerprint`.
std::optional<RunResult> decode_run(std::string_view text, std::string_view fingerprint);

// A journal file that exists and is damaged: its path, line and why.
struct JournalDamage : OutputError {
  using OutputError::OutputError;
};

class RunJournal {
 public:
  // Creates `dir` if it is missing. Throws OutputError when it cannot.
  explicit RunJournal(std::filesystem::path dir);

  const std::filesystem::path& dir() const { return dir_; }
  // Records a finished run (atomically: temporary name, fsync, rename).
  // Throws OutputError.
  void save(const std::string& condition, int index, std::string_view fingerprint, const RunResult& r) const;
  // The recorded result of that run, if a whole record with that fingerprint
  // exists; nullopt if none does or it holds another run. Throws
  // JournalDamage for a damaged one.
  std::optional<RunResult> load(const std::string& condition, int index, std::string_view fingerprint) const;

 private:
  std::filesystem::path file(const std::string& condition, int index) const;
  std::filesystem::path dir_;
};

}  // namespace waggle::experiment
