#include "analysis/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>

#include "analysis/claims.h"
#include "core/number.h"
#include "experiment/output.h"

namespace waggle::analysis {

using experiment::ConditionStats;
using experiment::OutputError;
using experiment::fixed;
using experiment::gnuplot_output_lines;
using experiment::gnuplot_quote;
using experiment::have_gnuplot;
using experiment::mean_ci;
using experiment::parse_double_field;
using experiment::parse_int_field;
using experiment::parse_uint_field;
using experiment::read_csv_file;
using experiment::run_gnuplot;
using experiment::write_file_atomic;

namespace fs = std::filesystem;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

namespace {

// The ratios of means the claims rest on, for one utility set, with the
// paper's; a ratio whose other condition (RCS, CRW) is missing is NaN.
struct SetRatios {
  const ConditionStats* set = nullptr;
  Ratio b_rcs, b_crw, i_rcs, p_rcs;
  double paper_b_rcs = 0.0, paper_b_crw = 0.0, paper_i_rcs = 0.0, paper_p_rcs = 0.0;
};

std::vector<SetRatios> set_ratios(const std::vector<ConditionStats>& stats) {
  const ConditionStats* rcs = find_condition(stats, "rcs");
  const ConditionStats* crw = find_condition(stats, "crw");
  const PaperRow* prcs = paper_row("rcs");
  const PaperRow* pcrw = paper_row("crw");
  const Ratio none{kNaN, kNaN, kNaN};
  std::vector<SetRatios> out;
  for (const ConditionStats* s : utility_sets(stats)) {
    const PaperRow* ps = paper_row(s->name);
    SetRatios r;
    r.set = s;
    r.b_rcs = rcs ? ratio_of_means(s->blocks, rcs->blocks) : none;
    r.b_crw = crw ? ratio_of_means(s->blocks, crw->blocks) : none;
    r.i_rcs = rcs ? ratio_of_means(rcs->inaccuracies, s->inaccuracies) : none;
    r.p_rcs = rcs ? ratio_of_means(s->performance, rcs->performance) : none;
    r.paper_b_rcs = ps->blocks / prcs->blocks;
    r.paper_b_crw = ps->blocks / pcrw->blocks;
    r.paper_i_rcs = prcs->inaccuracies / ps->inaccuracies;
    r.paper_p_rcs = ps->performance / prcs->performance;
    out.push_back(r);
  }
  return out;
}

}  // namespace

std::string ratios_csv(const std::vector<ConditionStats>& stats) {
  std::ostringstream os;
  os << "condition,ratio,value,ci_low,ci_high,paper\n";
  auto row = [&](const std::string& condition, const char* name, const Ratio& r, double paper) {
    os << condition << ',' << name << ',' << core::format_number(r.value) << ',' << core::format_number(r.ci_low) << ','
       << core::format_number(r.ci_high) << ',' << core::format_number(paper) << '\n';
  };
  const ConditionStats* rcs = find_condition(stats, "rcs");
  const ConditionStats* crw = find_condition(stats, "crw");
  for (const SetRatios& r : set_ratios(stats)) {
    if (rcs != nullptr) row(r.set->name, "b_rcs", r.b_rcs, r.paper_b_rcs);
    if (crw != nullptr) row(r.set->name, "b_crw", r.b_crw, r.paper_b_crw);
    if (rcs != nullptr) {
      row(r.set->name, "i_rcs", r.i_rcs, r.paper_i_rcs);
      row(r.set->name, "p_rcs", r.p_rcs, r.paper_p_rcs);
    }
  }
  if (rcs != nullptr && crw != nullptr) {
    row("rcs", "b_crw", ratio_of_means(rcs->blocks, crw->blocks), paper_row("rcs")->blocks / paper_row("crw")->blocks);
  }
  return os.str();
}

std::string paper_table_csv(const std::vector<ConditionStats>& stats) {
  std::ostringstream os;
  os << "condition,runs,B_mean,B_ci_low,B_ci_high,B_paper,I_mean,I_ci_low,I_ci_high,I_paper,"
        "P_mean,P_ci_low,P_ci_high,B_over_I_of_means,P_paper\n";
  for (const ConditionStats& c : stats) {
    const PaperRow* p = paper_row(c.name);
    os << c.name << ',' << c.runs << ',' << core::format_number(c.blocks.mean) << ','
       << core::format_number(c.blocks.ci_low) << ',' << core::format_number(c.blocks.ci_high) << ','
       << (p ? core::format_number(p->blocks) : "") << ',' << core::format_number(c.inaccuracies.mean) << ','
       << core::format_number(c.inaccuracies.ci_low) << ',' << core::format_number(c.inaccuracies.ci_high) << ','
       << (p ? core::format_number(p->inaccuracies) : "") << ',' << core::format_number(c.performance.mean) << ','
       << core::format_number(c.performance.ci_low) << ',' << core::format_number(c.performance.ci_high) << ','
       << core::format_number(c.ratio_of_means) << ',' << (p ? core::format_number(p->performance) : "") << '\n';
  }
  return os.str();
}

std::string paper_report_markdown(const std::vector<ConditionStats>& stats, const std::string& command) {
  std::ostringstream os;
  os << "# Table 3, reproduced\n\n"
     << "Made by `" << command << "` (this file, the CSVs and the figures beside it).\n"
     << "Ours: mean ± half-width of the 95% Student-t interval over " << (stats.empty() ? 0 : stats.front().runs)
     << " runs. The paper's P is mean B / mean I (its Table 3 values satisfy that), so both forms are shown.\n"
     << "I ours is the run total over all robots; I per 1,000 ticks is that total over the run's 1,000-tick "
        "intervals, the unit FORDYCA's collector most plausibly gave the paper's I in "
        "(results/paper/inaccuracy_units.md).\n\n"
     << "| condition | B ours | B paper | I ours | I ours per 1,000 ticks | I paper | P ours (mean of runs) | "
        "mean B / mean I | P paper |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const ConditionStats& c : stats) {
    const PaperRow* p = paper_row(c.name);
    // The run's length is the last sampled tick.
    const std::int64_t ticks = c.ticks.empty() ? 0 : c.ticks.back();
    std::string per_interval = "–";
    if (ticks > 0) {
      core::Summary s = c.inaccuracies;
      const double k = 1000.0 / static_cast<double>(ticks);
      s.mean *= k;
      s.ci_low *= k;
      s.ci_high *= k;
      s.half_width *= k;
      per_interval = mean_ci(s, 1);
    }
    os << "| " << c.name << " | " << mean_ci(c.blocks, 1) << " | " << (p ? fixed(p->blocks, 2) : "–") << " | "
       << mean_ci(c.inaccuracies, 1) << " | " << per_interval << " | " << (p ? fixed(p->inaccuracies, 1) : "–")
       << " | "
       << mean_ci(c.performance, 4) << " | " << fixed(c.ratio_of_means, 4) << " | "
       << (p ? fixed(p->performance, 4) : "–") << " |\n";
  }

  const ConditionStats* rcs = find_condition(stats, "rcs");
  const auto sets = utility_sets(stats);
  if (rcs != nullptr && !sets.empty()) {
    os << "\n## The ratios the paper's claims rest on\n\n"
       << "Ratio of means with a 95% interval (delta method); the paper's from its Table 3.\n\n"
       << "| set | B utility / B RCS | paper | B utility / B CRW | paper | I RCS / I utility | paper | "
          "P utility / P RCS | paper |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const SetRatios& r : set_ratios(stats)) {
      os << "| " << r.set->name << " | " << ratio_text(r.b_rcs) << " | " << fixed(r.paper_b_rcs, 2) << " | "
         << ratio_text(r.b_crw) << " | " << fixed(r.paper_b_crw, 2) << " | " << ratio_text(r.i_rcs) << " | "
         << fixed(r.paper_i_rcs, 2) << " | " << ratio_text(r.p_rcs) << " | " << fixed(r.paper_p_rcs, 2) << " |\n";
    }

    os << "\n## The paper's claims, checked on our runs\n\n"
       << "Each claim is tested by the 95% interval of a ratio of means: it holds when the whole interval is on "
          "the claim's side of the bound, fails when it is wholly on the other side, and is undecided otherwise.\n\n";
    for (const ClaimCheck& c : check_claims(stats)) {
      if (c.verdict == ClaimVerdict::kNotTested) continue;
      os << "- " << c.claim << ": " << claim_verdict_text(c.verdict);
      if (c.sets > 0) os << " (" << c.sets_hold << " of " << c.sets << " sets hold, " << c.sets_fail << " fail)";
      os << "; " << c.evidence << ".\n";
    }
  }
  if (const ConditionStats* silent = find_condition(stats, "silent")) {
    os << "\nThe `silent` control (memory, no radio; not in the paper): B " << mean_ci(silent->blocks, 1) << ", I "
       << mean_ci(silent->inaccuracies, 1) << ".\n";
  }
  return os.str();
}


void check_runs_table(const std::vector<std::vector<std::string>>& runs, const fs::path& path) {
  const std::string file = path.string();
  const std::vector<std::string> head = {"condition", "run", "seed", "B", "I", "P"};
  if (runs.empty() || runs.front().size() < head.size() ||
      !std::equal(head.begin(), head.end(), runs.front().begin())) {
    throw OutputError(file + " line 1: not a waggle runs table (its header must begin condition,run,seed,B,I,P)");
  }
  if (runs.size() < 2) throw OutputError(file + ": no runs below the header");
  std::map<std::string, std::map<std::int64_t, std::size_t>> seen;  // condition -> run -> line
  for (std::size_t r = 1; r < runs.size(); ++r) {
    const auto& f = runs[r];
    const std::string where = file + " line " + std::to_string(r + 1);
    if (f.size() != runs.front().size()) {
      throw OutputError(where + ": " + std::to_string(f.size()) + " fields where the header has " +
                        std::to_string(runs.front().size()));
    }
    if (f[0].empty()) throw OutputError(where + ": no condition name");
    const std::int64_t run = parse_int_field(f[1], where);
    if (run < 0) throw OutputError(where + ": run index " + f[1] + " is negative");
    (void)parse_uint_field(f[2], where);
    const std::int64_t b = parse_int_field(f[3], where), i = parse_int_field(f[4], where);
    if (b < 0 || i < 0) throw OutputError(where + ": B and I count blocks and inaccuracies and cannot be negative");
    const double p = parse_double_field(f[5], where);
    const double want = i > 0 ? static_cast<double>(b) / static_cast<double>(i) : std::nan("");
    if (i > 0 ? !(std::abs(p - want) <= 1e-12 * std::max(1.0, want)) : !std::isnan(p)) {
      throw OutputError(where + ": P " + f[5] + " is not B / I (" + f[3] + " / " + f[4] + ")");
    }
    if (const auto [it, fresh] = seen[f[0]].emplace(run, r + 1); !fresh) {
      throw OutputError(where + ": run " + f[1] + " of " + f[0] + " again (first on line " +
                        std::to_string(it->second) + "); a run counts once");
    }
  }
  for (const auto& [condition, indices] : seen) {
    std::int64_t expect = 0;
    for (const auto& [run, line] : indices) {
      if (run != expect) {
        throw OutputError(file + " line " + std::to_string(line) + ": " + condition + " has run " +
                          std::to_string(run) + " but no run " + std::to_string(expect) + ": the table is incomplete");
      }
      ++expect;
    }
  }
}

std::vector<ConditionStats> stats_from_outputs(const fs::path& dir) {
  const auto runs = read_csv_file(dir / "runs.csv");
  const auto series = read_csv_file(dir / "blocks_over_time.csv");
  check_runs_table(runs, dir / "runs.csv");
  std::vector<std::string> order;
  std::vector<std::vector<double>> b, i, p;
  auto slot = [&](const std::string& name) {
    for (std::size_t k = 0; k < order.size(); ++k) {
      if (order[k] == name) return k;
    }
    order.push_back(name);
    b.emplace_back();
    i.emplace_back();
    p.emplace_back();
    return order.size() - 1;
  };
  for (std::size_t r = 1; r < runs.size(); ++r) {
    const auto& f = runs[r];
    if (f.size() < 6) throw OutputError("runs.csv line " + std::to_string(r + 1) + " is malformed");
    const std::size_t k = slot(f[0]);
    const std::string where = (dir / "runs.csv").string() + " line " + std::to_string(r + 1);
    b[k].push_back(parse_double_field(f[3], where));
    i[k].push_back(parse_double_field(f[4], where));
    p[k].push_back(parse_double_field(f[5], where));
  }
  std::vector<ConditionStats> stats;
  for (std::size_t k = 0; k < order.size(); ++k) {
    ConditionStats c;
    c.name = order[k];
    c.runs = b[k].size();
    c.blocks = core::summarize(b[k]);
    c.inaccuracies = core::summarize(i[k]);
    c.performance = core::summarize(p[k]);
    c.ratio_of_means = c.inaccuracies.mean > 0 ? c.blocks.mean / c.inaccuracies.mean : kNaN;
    for (std::size_t r = 1; r < series.size(); ++r) {
      const auto& f = series[r];
      if (f.size() != 5 || f[0] != c.name) continue;
      core::Summary s;
      s.n = c.runs;
      const std::string where = (dir / "blocks_over_time.csv").string() + " line " + std::to_string(r + 1);
      s.mean = parse_double_field(f[2], where);
      s.ci_low = parse_double_field(f[3], where);
      s.ci_high = parse_double_field(f[4], where);
      s.half_width = (s.ci_high - s.ci_low) / 2;
      c.ticks.push_back(parse_int_field(f[1], where));
      c.cum_blocks.push_back(s);
    }
    stats.push_back(std::move(c));
  }
  return stats;
}

std::string write_paper_report(const fs::path& dir, const std::string& command,
                               std::optional<std::string>& plot_error) {
  const std::vector<ConditionStats> stats = stats_from_outputs(dir);
  write_file_atomic(dir / "conditions.csv", conditions_csv(stats));
  write_file_atomic(dir / "table3.csv", paper_table_csv(stats));
  write_file_atomic(dir / "ratios.csv", ratios_csv(stats));
  const std::string report = paper_report_markdown(stats, command);
  write_file_atomic(dir / "report.md", report);
  plot_error = plot_paper_figures(dir, stats);
  return report;
}

std::optional<std::string> plot_paper_figures(const fs::path& dir, const std::vector<ConditionStats>& stats) {
  // Data files the scripts read (kept beside the figures, so they can be redrawn).
  std::ostringstream perf;
  perf << "# index condition P_mean P_ci_low P_ci_high\n";
  int idx = 0;
  for (const ConditionStats& c : stats) {
    if (c.performance.n == 0) continue;  // CRW: P undefined (I = 0)
    perf << idx++ << ' ' << c.name << ' ' << core::format_number(c.performance.mean) << ' '
         << core::format_number(std::isnan(c.performance.ci_low) ? c.performance.mean : c.performance.ci_low) << ' '
         << core::format_number(std::isnan(c.performance.ci_high) ? c.performance.mean : c.performance.ci_high) << '\n';
  }
  write_file_atomic(dir / "fig3_performance.dat", perf.str());

  std::ostringstream blocks;
  for (const ConditionStats& c : stats) {
    blocks << "# " << c.name << "\n";
    for (std::size_t k = 0; k < c.ticks.size(); ++k) {
      const core::Summary& s = c.cum_blocks[k];
      blocks << c.ticks[k] << ' ' << core::format_number(s.mean) << ' '
             << core::format_number(std::isnan(s.ci_low) ? s.mean : s.ci_low) << ' '
             << core::format_number(std::isnan(s.ci_high) ? s.mean : s.ci_high) << '\n';
    }
    blocks << "\n\n";
  }
  write_file_atomic(dir / "blocks_over_time.dat", blocks.str());

  for (const char* ext : {"png", "svg"}) {
    const std::string term =
        std::string(ext) == "png" ? "pngcairo size 900,520 font ',10'" : "svg size 900,520 font ',10'";
    std::ostringstream gp;
    gp << "# Figure 3 of the paper: P = B / I per condition, mean of runs with 95% intervals.\n"
       << "set terminal " << term << "\n" << gnuplot_output_lines("fig3_performance." + std::string(ext))
       << "set title 'Swarm performance P = B / I per condition (95% CI)'\n"
       << "set ylabel 'P (log scale)'\nset logscale y\nset yrange [1e-5:1]\nset format y '10^{%L}'\n"
       << "set grid ytics\nset key off\nset boxwidth 0.6\n"
       << "set style fill solid 0.5 border -1\nset xtics rotate by -30\n"
       << "plot 'fig3_performance.dat' using 1:3:xtic(2) with boxes lc rgb '#4477aa', \\\n"
       << "     '' using 1:3:4:5 with yerrorbars lc rgb 'black' pt 0, \\\n"
       << "     '' using 1:($3*1.6):(sprintf('%.2g', $3)) with labels font ',8'\n";
    write_file_atomic(dir / ("fig3_performance_" + std::string(ext) + ".gp"), gp.str());

    std::ostringstream gb;
    gb << "# Blocks collected over time per condition: mean with a 95% band.\n"
       << "set terminal " << term << "\n" << gnuplot_output_lines("blocks_over_time." + std::string(ext))
       << "set title 'Blocks collected over time (mean of runs, 95% band)'\n"
       << "set xlabel 'tick'\nset ylabel 'cumulative blocks'\nset grid\nset key left top\n"
       << "plot ";
    // Twelve distinguishable colours (Paul Tol's muted and bright schemes);
    // utility sets dashed by beta_send so that they stay apart where they overlap.
    static constexpr const char* kColours[] = {"#332288", "#88ccee", "#44aa99", "#117733", "#999933", "#ddcc77",
                                               "#cc6677", "#882255", "#aa4499", "#4477aa", "#ee6677", "#228833"};
    for (std::size_t i = 0; i < stats.size(); ++i) {
      const std::string colour = std::string("rgb '") + kColours[i % 12] + "'";
      const int dash = stats[i].name.rfind("set", 0) == 0 ? 1 + static_cast<int>((i % 9) / 3) : 1;
      gb << (i ? ", \\\n     " : "") << "'blocks_over_time.dat' index " << i
         << " using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc " << colour << " notitle, \\\n"
         << "     '' index " << i << " using 1:2 with lines lw 2 dt " << dash << " lc " << colour << " title "
         << gnuplot_quote(stats[i].name);
    }
    gb << "\n";
    write_file_atomic(dir / ("blocks_over_time_" + std::string(ext) + ".gp"), gb.str());
  }

  if (!have_gnuplot()) {
    return std::string("gnuplot not found: figures not drawn (install gnuplot-nox; the .gp scripts are written)");
  }
  // Each figure is drawn to a temporary name and renamed when whole.
  for (const char* figure : {"fig3_performance", "blocks_over_time"}) {
    for (const char* ext : {"png", "svg"}) {
      const std::string name = figure, e = ext;
      if (auto err = run_gnuplot(dir, name + "_" + e + ".gp", name + "." + e)) return err;
    }
  }
  return std::nullopt;
}

}  // namespace waggle::analysis
