#pragma once
// The paper's reproduction report: our Table 3 beside the published one, the
// ratios its claims rest on, and checks of each claim; plots through gnuplot.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "analysis/ratios.h"
#include "experiment/replicate.h"

namespace waggle::analysis {

// Markdown: the side-by-side table, the ratios, and the claim checks.
std::string paper_report_markdown(const std::vector<experiment::ConditionStats>& stats, const std::string& command);
// CSV of the same side-by-side table.
std::string paper_table_csv(const std::vector<experiment::ConditionStats>& stats);
// ratios.csv: the ratios of means the paper's claims rest on, one row per
// (condition, ratio): b_rcs (B / B RCS), b_crw (B / B CRW), i_rcs (I RCS / I),
// p_rcs (P / P RCS) for each utility set, and b_crw for RCS; value, 95%
// interval (ratio_of_means) and the paper's value from its Table 3.
std::string ratios_csv(const std::vector<experiment::ConditionStats>& stats);

// Rebuilds per-condition statistics from a reproduction folder's runs.csv
// (B, I, P per run) and blocks_over_time.csv (the per-interval means and
// intervals), in the order conditions first appear. The in-process
// reproduction writes those files first and reports from them, so a report
// regenerated from the files is identical to the original. Throws experiment::OutputError.
// A runs table as waggle writes it (`rows` as csv_parse gives them, `path` for
// messages), or experiment::OutputError naming the line and why: every row as wide as the
// header, a condition name, run indices 0..n-1 once each per condition, a
// whole seed, B and I whole and >= 0, and P = B / I (NaN when I = 0). A
// damaged table is never averaged.
void check_runs_table(const std::vector<std::vector<std::string>>& rows, const std::filesystem::path& path);

std::vector<experiment::ConditionStats> stats_from_outputs(const std::filesystem::path& dir);

// Writes report.md, table3.csv and the figures into `dir` from
// stats_from_outputs(dir); returns the report text. `plot_error` is set when
// figures could not be drawn.
std::string write_paper_report(const std::filesystem::path& dir, const std::string& command,
                               std::optional<std::string>& plot_error);

// Writes gnuplot scripts and data for Figure 3 (P per condition with 95%
// intervals) and blocks collected over time per condition, and runs gnuplot
// on them to make PNG and SVG files. Returns an error message, or nothing on
// success; a missing gnuplot is an error message, not an exception.
std::optional<std::string> plot_paper_figures(const std::filesystem::path& dir,
                                              const std::vector<experiment::ConditionStats>& stats);

}  // namespace waggle::analysis
