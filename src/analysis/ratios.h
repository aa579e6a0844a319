#pragma once
// What the report and the claim checks compare: the paper's Table 3, and
// ratios of means between conditions with their intervals.

#include <string>
#include <vector>

#include "core/stats.h"
#include "experiment/replicate.h"

namespace waggle::analysis {

// A row of White, Harwell & Gini's Table 3 (mean of 50 runs).
struct PaperRow {
  const char* condition;  // set1..set9, rcs, crw
  double blocks;
  double inaccuracies;
  double performance;  // NaN for CRW
};
const std::vector<PaperRow>& paper_table3();
const PaperRow* paper_row(const std::string& condition);

// mean(a) / mean(b) with a 95% interval by the delta method (independent
// samples; Student t at the Welch-Satterthwaite degrees of freedom).
struct Ratio {
  double value = 0.0;
  double ci_low = 0.0;
  double ci_high = 0.0;
};
Ratio ratio_of_means(const core::Summary& a, const core::Summary& b);

// Helpers of the report and the claim checks (claims.h): a condition by name
// (nullptr if absent), the utility sets 1-9 present in order, and a ratio
// as "1.56 [1.50, 1.62]" (two significant digits below 0.1; the value alone
// without an interval).
const experiment::ConditionStats* find_condition(const std::vector<experiment::ConditionStats>& stats,
                                                 const std::string& name);
std::vector<const experiment::ConditionStats*> utility_sets(const std::vector<experiment::ConditionStats>& stats);
std::string ratio_text(const Ratio& r);

}  // namespace waggle::analysis
