#pragma once
// Sweep outputs on disk, and their collation into per-point statistics.
//
// A sweep folder holds:
//   manifest.csv        run_id, point, run, seed, fingerprint: every run the sweep has
//   points.csv          point, then one column per sweep variable
//   runs/<run_id>/      series.csv, summary.json (written last: marks the run complete)
//   summary.csv/.md     per-point statistics, written by collate
// In-process sweeps, GNU Parallel and Slurm shards all write the same run
// folders, and all are summarised by collate_sweep from disk, so their
// statistics are byte-identical.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "experiment/output.h"
#include "scenario/sweep.h"

namespace waggle::analysis {

struct ManifestRow {
  std::string run_id;
  std::string point;
  int run = 0;
  std::uint64_t seed = 0;
  std::string fingerprint;
};

// The manifest of a loaded sweep (in the order of its points and runs).
std::vector<ManifestRow> sweep_manifest(const scenario::Sweep& sw);
std::string manifest_csv(const std::vector<ManifestRow>& rows);
std::string points_csv(const scenario::Sweep& sw);

// How `waggle sweep` may treat an existing folder. A sweep folder is shared:
// in-process runs, GNU Parallel plan lines and Slurm shards, in separate
// processes and on separate hosts, all resume into it.
struct SweepFolderOptions {
  bool force = false;   // clear a folder of another sweep (only one waggle made)
  bool shared = false;  // this process is one of several (a shard or --run): never clear
};
// Makes `dir` ready for the sweep whose manifest and points are given:
//  - the folder of the same sweep (an equal manifest.csv) is kept as it is
//    (its finished runs are skipped), points.csv refreshed if it differs;
//  - a new or empty folder (or one another process of this sweep is just
//    creating) gets the marker, the manifest and the points;
//  - any other folder is refused, unless `force` and not `shared`, and it is
//    a folder waggle made holding none of `inputs` and nothing waggle did not
//    write: then the new sweep is staged beside it (experiment::OutputDir), and the
//    returned experiment::OutputDir's path() is where the sweep runs; its commit() swaps
//    the new folder in whole. Until then, and if the sweep fails or is
//    interrupted, the old folder stays as it was.
// Returns the staging experiment::OutputDir, or nothing when the sweep runs in `dir`.
// Throws experiment::OutputError naming the folder and what to do.
std::optional<experiment::OutputDir> prepare_sweep_folder(
    const std::filesystem::path& dir, const std::string& manifest_text, const std::string& points_text,
    const std::vector<std::string>& inputs, const std::string& made_by, const SweepFolderOptions& options);

// points.csv and manifest.csv of the sweep folder `dir` as a sweep writes them
// (rows as csv_parse gives them, neither empty), or CollateInputError naming
// the file, line and why: a header of their own, every row as wide as it, each
// point and run id once, each (point, run) once, and every run's point listed.
void check_points_and_manifest(const std::filesystem::path& dir, const std::vector<std::vector<std::string>>& points,
                               const std::vector<std::vector<std::string>>& manifest);

// True when runs/<run_id>/summary.json exists, is whole, and carries `fingerprint`.
bool run_complete(const std::filesystem::path& sweep_dir, const ManifestRow& row);

// Thrown by collate_sweep when runs are missing or incomplete; what() lists them.
struct IncompleteSweep : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Thrown by collate_sweep, before anything is written, when `dir` is not a
// sweep folder (missing, or no manifest.csv / points.csv) or the plot
// variable is not one of the sweep's: bad input, not an unfinished sweep.
struct CollateInputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CollateOptions {
  std::string plot_x;  // a sweep variable to plot B, I and P against ("" = no plots)
};
struct CollateOutcome {
  std::string markdown;                 // the summary table, also written to summary.md
  std::optional<std::string> plot_error;  // set when plots were asked for and not drawn
};

// Reads every run of the manifest in `dir` and writes summary.csv and
// summary.md (and plots; each figure drawn to a temporary name and renamed).
// Throws CollateInputError for a folder that is not a sweep's or an unknown
// plot variable, IncompleteSweep listing missing or incomplete runs (both
// writing nothing), experiment::OutputError on I/O failure.
CollateOutcome collate_sweep(const std::filesystem::path& dir, const CollateOptions& options);

}  // namespace waggle::analysis
