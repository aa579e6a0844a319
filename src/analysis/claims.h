#pragma once
// The paper's five claims, checked on `waggle paper` results: one set of runs
// (the report's claim section) or several readings at once (`waggle claims`).

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/ratios.h"

namespace waggle::analysis {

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
  std::string key;    // utility_b, rcs_i, utility_p, rcs_crw, sets_alike
  std::string claim;  // in words, with its test
  ClaimVerdict verdict = ClaimVerdict::kNotTested;
  std::size_t sets_hold = 0, sets_fail = 0, sets = 0;  // per-set claims
  std::string evidence;  // the ratio(s) with their intervals (lowest and highest)
};
// The five checks, in the order above. A claim whose conditions are missing
// from `stats` is kNotTested.
std::vector<ClaimCheck> check_claims(const std::vector<experiment::ConditionStats>& stats);
// The same ratios from the paper's Table 3 (point values, no intervals).
std::vector<ClaimCheck> paper_claims();

// One folder of `waggle paper` results and the name it goes by (a reading).
struct NamedResults {
  std::string name;
  std::filesystem::path dir;
  std::vector<experiment::ConditionStats> stats;
};
// The first line of claims_matrix_markdown's text.
inline constexpr const char* kClaimsTitle = "# The paper's claims under each reading";
// Markdown: the claims matrix, reading x claim, with the paper's own values
// on the first row, then each reading's evidence in full.
std::string claims_matrix_markdown(const std::vector<NamedResults>& results,
                                   const std::string& command);

}  // namespace waggle::analysis
