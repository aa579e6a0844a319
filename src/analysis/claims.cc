// The paper's claims checked on one set of runs, and the reading x claim
// matrix over several (see claims.h).

#include "analysis/claims.h"

#include <cmath>
#include <sstream>

#include "experiment/output.h"

namespace waggle::analysis {

using experiment::ConditionStats;
using experiment::fixed;

const char* claim_verdict_text(ClaimVerdict v) {
  switch (v) {
    case ClaimVerdict::kHolds:
      return "holds";
    case ClaimVerdict::kFails:
      return "fails";
    case ClaimVerdict::kUndecided:
      return "undecided";
    case ClaimVerdict::kMixed:
      return "mixed";
    case ClaimVerdict::kNotTested:
      break;
  }
  return "not tested";
}

namespace {

// What a claim says of a ratio and its bound.
enum class Side { kAbove, kAtLeast, kAtMost };

// The verdict of one ratio's interval against `bound`: holds when the whole
// interval satisfies the claim, fails when the whole interval contradicts it.
// With `points`, the value alone decides (the paper's table has no intervals).
ClaimVerdict ratio_verdict(Ratio r, double bound, Side side, bool points) {
  if (points) r.ci_low = r.ci_high = r.value;
  if (std::isnan(r.value) || std::isnan(r.ci_low) || std::isnan(r.ci_high))
    return ClaimVerdict::kUndecided;
  bool holds = false, fails = false;
  switch (side) {
    case Side::kAbove:
      holds = r.ci_low > bound;
      fails = r.ci_high < bound;
      break;
    case Side::kAtLeast:
      holds = r.ci_low >= bound;
      fails = r.ci_high < bound;
      break;
    case Side::kAtMost:
      holds = r.ci_high <= bound;
      fails = r.ci_low > bound;
      break;
  }
  return holds ? ClaimVerdict::kHolds : (fails ? ClaimVerdict::kFails : ClaimVerdict::kUndecided);
}

// A claim over the utility sets: `ratio` of each set, tested against `bound`.
template <typename RatioOf>
ClaimCheck per_set_claim(std::string key, std::string claim,
                         const std::vector<const ConditionStats*>& sets, RatioOf ratio,
                         double bound, Side side, bool points) {
  ClaimCheck c;
  c.key = std::move(key);
  c.claim = std::move(claim);
  c.sets = sets.size();
  const ConditionStats* lo_set = nullptr;
  const ConditionStats* hi_set = nullptr;
  Ratio lo{}, hi{};
  for (const ConditionStats* s : sets) {
    const Ratio r = ratio(*s);
    const ClaimVerdict v = ratio_verdict(r, bound, side, points);
    c.sets_hold += v == ClaimVerdict::kHolds ? 1 : 0;
    c.sets_fail += v == ClaimVerdict::kFails ? 1 : 0;
    if (lo_set == nullptr || r.value < lo.value) lo_set = s, lo = r;
    if (hi_set == nullptr || r.value > hi.value) hi_set = s, hi = r;
  }
  if (c.sets == 0) return c;
  c.verdict = c.sets_hold == c.sets            ? ClaimVerdict::kHolds
              : c.sets_fail == c.sets          ? ClaimVerdict::kFails
              : c.sets_hold + c.sets_fail == 0 ? ClaimVerdict::kUndecided
                                               : ClaimVerdict::kMixed;
  c.evidence = lo_set == hi_set ? lo_set->name + " " + ratio_text(lo)
                                : "from " + lo_set->name + " " + ratio_text(lo) + " to " +
                                      hi_set->name + " " + ratio_text(hi);
  return c;
}

const char* const kClaimUtilityB =
    "Every utility set collects more blocks than RCS (B utility / B RCS > 1)";
const char* const kClaimRcsI =
    "RCS has at least twice the inaccuracies of every utility set (I RCS / I utility >= 2)";
const char* const kClaimUtilityP =
    "P of every utility set is above P of RCS (P utility / P RCS > 1)";
const char* const kClaimRcsCrw = "RCS collects more blocks than CRW (B RCS / B CRW > 1)";
const char* const kClaimAlike =
    "The nine utility sets collect alike (B best set / B worst set <= 1.1)";

}  // namespace

namespace {

std::vector<ClaimCheck> check(const std::vector<ConditionStats>& stats, bool points) {
  const ConditionStats* rcs = find_condition(stats, "rcs");
  const ConditionStats* crw = find_condition(stats, "crw");
  const auto sets = utility_sets(stats);
  std::vector<ClaimCheck> out;
  const std::vector<const ConditionStats*> none;
  const auto& with_rcs = rcs != nullptr ? sets : none;
  out.push_back(per_set_claim(
      "utility_b", kClaimUtilityB, with_rcs,
      [&](const ConditionStats& s) { return ratio_of_means(s.blocks, rcs->blocks); }, 1.0,
      Side::kAbove, points));
  out.push_back(per_set_claim(
      "rcs_i", kClaimRcsI, with_rcs,
      [&](const ConditionStats& s) { return ratio_of_means(rcs->inaccuracies, s.inaccuracies); },
      2.0, Side::kAtLeast, points));
  out.push_back(per_set_claim(
      "utility_p", kClaimUtilityP, with_rcs,
      [&](const ConditionStats& s) { return ratio_of_means(s.performance, rcs->performance); }, 1.0,
      Side::kAbove, points));
  ClaimCheck rc;
  rc.key = "rcs_crw";
  rc.claim = kClaimRcsCrw;
  if (rcs != nullptr && crw != nullptr) {
    const Ratio r = ratio_of_means(rcs->blocks, crw->blocks);
    rc.verdict = ratio_verdict(r, 1.0, Side::kAbove, points);
    rc.evidence = ratio_text(r);
  }
  out.push_back(rc);
  ClaimCheck al;
  al.key = "sets_alike";
  al.claim = kClaimAlike;
  if (sets.size() >= 2) {
    const ConditionStats* best = sets.front();
    const ConditionStats* worst = sets.front();
    for (const ConditionStats* s : sets) {
      if (s->blocks.mean > best->blocks.mean) best = s;
      if (s->blocks.mean < worst->blocks.mean) worst = s;
    }
    const Ratio r = ratio_of_means(best->blocks, worst->blocks);
    al.verdict = ratio_verdict(r, 1.1, Side::kAtMost, points);
    al.evidence = best->name + " / " + worst->name + " " + ratio_text(r) + " (B " +
                  fixed(worst->blocks.mean, 1) + " to " + fixed(best->blocks.mean, 1) + ")";
  }
  out.push_back(al);
  return out;
}

}  // namespace

std::vector<ClaimCheck> check_claims(const std::vector<ConditionStats>& stats) {
  return check(stats, false);
}

std::vector<ClaimCheck> paper_claims() {
  // Table 3 as ConditionStats of one "run" each: the ratios are the paper's
  // point values, judged without an interval.
  std::vector<ConditionStats> stats;
  for (const PaperRow& p : paper_table3()) {
    ConditionStats c;
    c.name = p.condition;
    c.runs = 1;
    for (core::Summary* s : {&c.blocks, &c.inaccuracies, &c.performance}) s->n = 1;
    c.blocks.mean = p.blocks;
    c.inaccuracies.mean = p.inaccuracies;
    c.performance.mean = p.performance;
    stats.push_back(std::move(c));
  }
  return check(stats, true);
}

std::string claims_matrix_markdown(const std::vector<NamedResults>& results,
                                   const std::string& command) {
  std::ostringstream os;
  os << kClaimsTitle << "\n\n"
     << "Made by `" << command
     << "` from each folder's runs.csv; every number below is the program's.\n"
     << "Each claim is tested by the 95% interval of a ratio of means (delta method): it **holds** "
        "when the "
        "whole interval is on the claim's side of the bound, **fails** when it is wholly on the "
        "other side, "
        "and is **undecided** otherwise; a claim over the nine utility sets is **mixed** when some "
        "sets hold "
        "and others do not. The paper's row applies the same tests to its Table 3's means (no "
        "intervals).\n\n";
  const std::vector<ClaimCheck> paper = paper_claims();
  os << "| reading | runs |";
  for (const ClaimCheck& c : paper) os << ' ' << c.key << " |";
  os << "\n|---|---|";
  for (std::size_t k = 0; k < paper.size(); ++k) os << "---|";
  os << '\n';
  auto cell = [](const ClaimCheck& c) {
    std::string t = claim_verdict_text(c.verdict);
    if (c.sets > 0 && c.verdict != ClaimVerdict::kNotTested)
      t += " (" + std::to_string(c.sets_hold) + "/" + std::to_string(c.sets) + ")";
    return t;
  };
  os << "| paper (Table 3) | 50 per condition |";
  for (const ClaimCheck& c : paper) os << ' ' << cell(c) << " |";
  os << '\n';
  std::vector<std::vector<ClaimCheck>> checks;
  for (const NamedResults& r : results) {
    checks.push_back(check_claims(r.stats));
    os << "| " << r.name << " | " << (r.stats.empty() ? 0 : r.stats.front().runs)
       << " per condition |";
    for (const ClaimCheck& c : checks.back()) os << ' ' << cell(c) << " |";
    os << '\n';
  }
  os << "\n(k/9): the number of utility sets for which the claim holds.\n\n## The claims\n\n";
  for (const ClaimCheck& c : paper) os << "- `" << c.key << "`: " << c.claim << ".\n";
  os << "\n## The evidence\n\nRatios of means with their 95% intervals; for claims over the "
        "utility sets, the "
        "lowest and the highest set.\n\n### paper (Table 3, its means)\n\n";
  for (const ClaimCheck& c : paper)
    os << "- `" << c.key << "`: " << claim_verdict_text(c.verdict) << "; " << c.evidence << ".\n";
  for (std::size_t k = 0; k < results.size(); ++k) {
    os << "\n### " << results[k].name << " (`" << results[k].dir.generic_string() << "`)\n\n";
    for (const ClaimCheck& c : checks[k]) {
      os << "- `" << c.key << "`: " << claim_verdict_text(c.verdict);
      if (!c.evidence.empty()) os << "; " << c.evidence;
      os << ".\n";
    }
  }
  return os.str();
}

}  // namespace waggle::analysis
