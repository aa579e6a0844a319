#pragma once
// The paper's reproduction report: our Table 3 beside the published one, the
// ratios its claims rest on, and checks of each claim; plots through gnuplot.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "experiment/replicate.h"

namespace waggle::experiment {

// A row of White, Harwell & Gini's Table 3 (mean of 50 runs).
struct PaperRow {
  const char* condition;  // set1..set9, rcs, crw
  double blocks;
  double inaccuracies;
  double performance;  // NaN for CRW
};
const std::vector<PaperRow>& paper_table3();
const PaperRow* paper_row(const std::string& condition);

// mean(a) / mean(b) with a 95% interval by the delta method (independent samples).
struct Ratio {
  double value = 0.0;
  double ci_low = 0.0;
  double ci_high = 0.0;
};
Ratio ratio_of_means(const core::Summary& a, const core::Summary& b);

// The paper's claims, each tested on one set of runs by the 95% interval of
// a ratio of means (ratio_of_means):
//   utility_b:  B of each utility set / B of RCS above 1
//   rcs_i:      I of RCS / I of each utility set at least 2
//   utility_p:  P of each utility set / P of RCS above 1
//   rcs_crw:    B of RCS / B of CRW above 1
//   sets_alike: B of the best utility set / B of the worst at most 1.1 (the
//               paper's own spread is 1.03)
// A single ratio holds when its whole interval is on the claim's side of the
// bound, fails when its whole interval is on the other side, and is
// undecided otherwise. A claim over the nine sets holds when every set holds,
// fails when every set fails, and is mixed otherwise.
enum class ClaimVerdict { kHolds, kFails, kUndecided, kMixed, kNotTested };
const char* claim_verdict_text(ClaimVerdict v);  // "holds", "fails", ...

struct ClaimCheck {
  std::string key;       // utility_b, rcs_i, utility_p, rcs_crw, sets_alike
  std::string claim;     // in words, with its test
  ClaimVerdict verdict = ClaimVerdict::kNotTested;
  std::size_t sets_hold = 0, sets_fail = 0, sets = 0;  // per-set claims
  std::string evidence;  // the ratio(s) with their intervals (lowest and highest)
};
// The five checks, in the order above. A claim whose conditions are missing
// from `stats` is kNotTested.
std::vector<ClaimCheck> check_claims(const std::vector<ConditionStats>& stats);
// The same ratios from the paper's Table 3 (point values, no intervals).
std::vector<ClaimCheck> paper_claims();

// One folder of `waggle paper` results and the name it goes by (a reading).
struct NamedResults {
  std::string name;
  std::filesystem::path dir;
  std::vector<ConditionStats> stats;
};
// The first line of claims_matrix_markdown's text.
inline constexpr const char* kClaimsTitle = "# The paper's claims under each reading";
// Markdown: the claims matrix, reading x claim, with the paper's own values
// on the first row, then each reading's evidence in full.
std::string claims_matrix_markdown(const std::vector<NamedResults>& results, const std::string& command);

// Markdown: the side-by-side table, the ratios, and the claim checks.
std::string paper_report_markdown(const std::vector<ConditionStats>& stats, const std::string& command);
// CSV of the same side-by-side table.
std::string paper_table_csv(const std::vector<ConditionStats>& stats);

// Rebuilds per-condition statistics from a reproduction folder's runs.csv
// (B, I, P per run) and blocks_over_time.csv (the per-interval means and
// intervals), in the order conditions first appear. The in-process
// reproduction writes those files first and reports from them, so a report
// regenerated from the files is identical to the original. Throws OutputError.
std::vector<ConditionStats> stats_from_outputs(const std::filesystem::path& dir);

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
                                              const std::vector<ConditionStats>& stats);

}  // namespace waggle::experiment
