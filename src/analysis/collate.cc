#include "analysis/collate.h"

#include "core/number.h"
#include "robots/forager.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/stats.h"
#include "experiment/output.h"
#include "experiment/replicate.h"

namespace waggle::analysis {

using experiment::OutputDir;
using experiment::OutputError;
using experiment::add_output_names;
using experiment::check_replaceable;
using experiment::csv_quote;
using experiment::fixed;
using experiment::gnuplot_output_lines;
using experiment::gnuplot_quote;
using experiment::has_output_marker;
using experiment::have_gnuplot;
using experiment::kOutputMarker;
using experiment::mean_ci;
using experiment::parse_int_field;
using experiment::parse_uint_field;
using experiment::read_csv_file;
using experiment::read_file;
using experiment::replication_seed;
using experiment::run_fingerprint;
using experiment::run_gnuplot;
using experiment::write_file_atomic;
using experiment::write_output_marker;
using scenario::Sweep;
using scenario::SweepPoint;
using scenario::SweepVariable;
using scenario::run_id;

namespace fs = std::filesystem;

std::vector<ManifestRow> sweep_manifest(const Sweep& sw) {
  std::vector<ManifestRow> rows;
  for (const SweepPoint& p : sw.points) {
    for (int i = 0; i < sw.runs; ++i) {
      ManifestRow r;
      r.run_id = run_id(p.id, i);
      r.point = p.id;
      r.run = i;
      r.seed = replication_seed(p.scenario.model.run.seed, p.scenario.seed_name, i);
      r.fingerprint = run_fingerprint(p.scenario, r.seed);
      rows.push_back(r);
    }
  }
  return rows;
}

std::string manifest_csv(const std::vector<ManifestRow>& rows) {
  std::ostringstream os;
  os << "run_id,point,run,seed,fingerprint\n";
  for (const ManifestRow& r : rows) {
    os << r.run_id << ',' << r.point << ',' << r.run << ',' << r.seed << ',' << r.fingerprint << '\n';
  }
  return os.str();
}

std::string points_csv(const Sweep& sw) {
  std::ostringstream os;
  os << "point";
  for (const SweepVariable& v : sw.variables) os << ',' << csv_quote(v.name);
  os << '\n';
  for (const SweepPoint& p : sw.points) {
    os << p.id;
    for (const auto& [name, value] : p.assignment) os << ',' << csv_quote(value);
    os << '\n';
  }
  return os.str();
}

namespace {

// A value in a Markdown table cell: a '|' (channel specs hold them) is
// escaped, or it would end the cell even inside a code span.
std::string table_cell(const std::string& v) {
  std::string out;
  for (const char c : v) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}


struct RunValues {
  std::uint64_t blocks = 0;
  std::uint64_t inaccuracies = 0;
  double delivery_ratio = 0.0;  // NaN without radio traffic
  // The run's diagnostics (summaries written before trips were counted have
  // none): every robots::TripCounters field, then the robots' integrated claims.
  std::optional<std::vector<double>> diagnostics;
};

// The columns of diagnostics.csv, each a per-run value (mean and interval over
// a point's runs): the trip counters, the robots sharing one target, and the
// claims integrated.
std::vector<std::string> diagnostic_names() {
  std::vector<std::string> n;
  for (const auto& f : robots::kTripCounterFields) n.emplace_back(f.name);
  n.emplace_back("robots_per_target");
  n.emplace_back("integrated");
  return n;
}

std::optional<std::vector<double>> read_diagnostics(const nlohmann::json& j) {
  const auto trips = j.find("trips");
  const auto comm = j.find("comm");
  if (trips == j.end() || !trips->is_object() || comm == j.end() || !comm->is_object()) return std::nullopt;
  std::vector<double> v;
  for (const auto& f : robots::kTripCounterFields) {
    const auto x = trips->find(std::string(f.name));
    if (x == trips->end() || !x->is_number_unsigned()) return std::nullopt;
    v.push_back(static_cast<double>(x->get<std::uint64_t>()));
  }
  const double seekers = v[v.size() - 2], targets = v[v.size() - 1];
  v.push_back(targets > 0 ? seekers / targets : std::numeric_limits<double>::quiet_NaN());
  const auto integrated = comm->find("integrated");
  if (integrated == comm->end() || !integrated->is_number_unsigned()) return std::nullopt;
  v.push_back(static_cast<double>(integrated->get<std::uint64_t>()));
  return v;
}

std::optional<RunValues> read_run(const fs::path& dir, const ManifestRow& row) {
  const std::optional<std::string> file = read_file(dir / "runs" / row.run_id / "summary.json");
  if (!file) return std::nullopt;
  // A summary that does not parse as JSON (a truncated or damaged file), or
  // lacks the fields below with their types, is incomplete: the sweep makes
  // that run again.
  const nlohmann::json j = nlohmann::json::parse(*file, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return std::nullopt;
  const auto fp = j.find("fingerprint");
  const auto b = j.find("blocks");
  const auto i = j.find("inaccuracies");
  if (fp == j.end() || !fp->is_string() || fp->get<std::string>() != row.fingerprint) return std::nullopt;
  if (b == j.end() || !b->is_number_unsigned() || i == j.end() || !i->is_number_unsigned()) return std::nullopt;
  RunValues v;
  v.blocks = b->get<std::uint64_t>();
  v.inaccuracies = i->get<std::uint64_t>();
  v.delivery_ratio = std::numeric_limits<double>::quiet_NaN();  // null: no radio traffic
  if (const auto dr = j.find("delivery_ratio"); dr != j.end() && !dr->is_null()) {
    if (!dr->is_number()) return std::nullopt;
    v.delivery_ratio = dr->get<double>();
  }
  v.diagnostics = read_diagnostics(j);
  return v;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    throw CollateInputError("'" + p.parent_path().string() + "' is not a sweep folder (it has no " +
                            p.filename().string() + ")");
  }
  return read_csv_file(p);
}

// diagnostics.csv and its Markdown table: per point, each diagnostic's mean and 95%
// interval over runs. Written only when every run has them.
void write_diagnostics(const fs::path& dir, const std::vector<std::vector<std::string>>& points,
                       const std::map<std::string, std::vector<RunValues>>& by_point) {
  for (const auto& [point, runs] : by_point) {
    for (const RunValues& r : runs) {
      if (!r.diagnostics) return;
    }
  }
  const std::vector<std::string> names = diagnostic_names();
  std::ostringstream csv, md;
  csv << "point,runs";
  md << "| point | runs";
  for (const std::string& n : names) {
    csv << ',' << n << "_mean," << n << "_ci_low," << n << "_ci_high";
    md << " | " << n;
  }
  csv << '\n';
  md << " |\n|---|---";
  for (std::size_t k = 0; k < names.size(); ++k) md << "|---";
  md << "|\n";
  for (std::size_t k = 1; k < points.size(); ++k) {
    const auto it = by_point.find(points[k][0]);
    const std::vector<RunValues> none;
    const std::vector<RunValues>& runs = it == by_point.end() ? none : it->second;
    csv << points[k][0] << ',' << runs.size();
    md << "| " << points[k][0] << " | " << runs.size();
    for (std::size_t c = 0; c < names.size(); ++c) {
      std::vector<double> v;
      for (const RunValues& r : runs) v.push_back((*r.diagnostics)[c]);
      const core::Summary s = core::summarize(v);
      csv << ',' << core::format_number(s.mean) << ',' << core::format_number(s.ci_low) << ','
          << core::format_number(s.ci_high);
      md << " | " << mean_ci(s, names[c] == "robots_per_target" ? 2 : 1);
    }
    csv << '\n';
    md << " |\n";
  }
  md << "\nPer run: trips started from an own sighting or a claim, ended by a pickup (on_way: of a block other than "
        "the target), at nothing, or abandoned; robots heading for a block and the distinct cells they head for, "
        "summed over the metrics samples, and their ratio, the robots sharing one target; claims integrated. Mean "
        "± half-width of the 95% Student-t interval over runs.\n";
  write_file_atomic(dir / "diagnostics.csv", csv.str());
  write_file_atomic(dir / "diagnostics.md", md.str());
}

}  // namespace

// Every name a sweep writes at its folder's top level (the marker lists them,
// so that --force keeps anything else: experiment/output.h).
const std::vector<std::string> kSweepOutputNames = {
    "manifest.csv",  "points.csv",  "runs",     "plan.txt",   "summary.csv",    "summary.md",    "diagnostics.csv",
    "diagnostics.md", "plot.dat",   "summary.png", "summary.svg", "summary_png.gp", "summary_svg.gp"};

std::optional<OutputDir> prepare_sweep_folder(const fs::path& dir, const std::string& manifest_text,
                                              const std::string& points_text, const std::vector<std::string>& inputs,
                                              const std::string& made_by, const SweepFolderOptions& options) {
  // A sweep folder is shared: in-process runs, GNU Parallel plan lines and
  // Slurm shards, in separate processes and on separate hosts, all resume
  // into it, and a run is complete when its summary.json is there. So only
  // one process replaces a folder of another sweep (--force, not a shard or
  // a plan line): it stages the new sweep beside the old folder and swaps it
  // in whole when the sweep is done (--plan: when the plan is written), as
  // `waggle run` does.
  std::error_code ec;
  const bool has_manifest = fs::exists(dir / "manifest.csv", ec);
  const bool reuse = has_manifest && read_file(dir / "manifest.csv") == manifest_text;
  // Only the marker and other writers' temporary files: a folder another
  // process of this sweep is just creating.
  bool fresh = true;
  if (fs::is_directory(dir, ec)) {
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string n = e.path().filename().string();
      fresh &= n == kOutputMarker || n.find(".tmp.") != std::string::npos;
    }
  }
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw OutputError("output path '" + dir.string() + "' exists and is not a folder");
  }
  if (reuse) {
    // This sweep's own folder: finished runs are kept and skipped.
    if (!has_output_marker(dir)) write_output_marker(dir, made_by);
  } else if (fs::exists(dir, ec) && !fresh) {
    const std::string what = has_manifest ? "holds a different sweep (its manifest differs: the file, --set or "
                                            "the code changed)"
                                          : "is not a sweep folder";
    if (!options.force) {
      throw OutputError("'" + dir.string() + "' " + what + "; use --force to discard it (only a folder waggle "
                        "made), or another --out");
    }
    if (options.shared) {
      check_replaceable(dir, inputs);  // what the folder is first, then why a shard may not replace it
      throw OutputError("'" + dir.string() + "' " + what + "; a shard or --run may not discard it (other " +
                        "processes may be writing into it): reset it once with `waggle sweep FILE --out DIR " +
                        "--force --plan`, then start the shards");
    }
    std::optional<OutputDir> staged;
    staged.emplace(OutputDir::open(dir, true, inputs, made_by));  // check_replaceable, then the staging folder
    write_file_atomic(staged->path() / "manifest.csv", manifest_text);
    write_file_atomic(staged->path() / "points.csv", points_text);
    add_output_names(staged->path(), kSweepOutputNames);
    return staged;
  } else if (fs::exists(dir, ec)) {
    // Empty, or being created by another process of this sweep.
    if (!has_output_marker(dir)) write_output_marker(dir, made_by);
  } else {
    OutputDir::open(dir, false, inputs, made_by).commit();
  }
  // Written once per sweep, not by every shard and plan line: a matching
  // manifest is left as it is.
  if (!reuse) write_file_atomic(dir / "manifest.csv", manifest_text);
  if (!reuse || read_file(dir / "points.csv") != points_text) write_file_atomic(dir / "points.csv", points_text);
  add_output_names(dir, kSweepOutputNames);
  return std::nullopt;
}

void check_points_and_manifest(const fs::path& dir, const std::vector<std::vector<std::string>>& points,
                               const std::vector<std::vector<std::string>>& manifest) {
  const std::string pfile = (dir / "points.csv").string(), mfile = (dir / "manifest.csv").string();
  const std::string advice = " (the sweep's bookkeeping is damaged; rerun it with --force)";
  if (points.front().empty() || points.front()[0] != "point") {
    throw CollateInputError(pfile + " line 1: not a sweep's points table (its header must begin with 'point')" +
                            advice);
  }
  std::map<std::string, std::size_t> point_line;
  for (std::size_t k = 1; k < points.size(); ++k) {
    const std::string where = pfile + " line " + std::to_string(k + 1);
    if (points[k].size() != points.front().size()) {
      throw CollateInputError(where + ": " + std::to_string(points[k].size()) + " fields where the header has " +
                              std::to_string(points.front().size()) + advice);
    }
    if (const auto [it, fresh] = point_line.emplace(points[k][0], k + 1); !fresh) {
      throw CollateInputError(where + ": point '" + points[k][0] + "' again (first on line " +
                              std::to_string(it->second) + ")" + advice);
    }
  }
  const std::vector<std::string> head = {"run_id", "point", "run", "seed", "fingerprint"};
  if (manifest.front() != head) {
    throw CollateInputError(mfile + " line 1: not a sweep manifest (its header must be " +
                            "run_id,point,run,seed,fingerprint)" + advice);
  }
  std::map<std::string, std::size_t> id_line, pair_line;
  for (std::size_t k = 1; k < manifest.size(); ++k) {
    const auto& f = manifest[k];
    const std::string where = mfile + " line " + std::to_string(k + 1);
    if (f.size() != head.size()) continue;  // reported below with the run's fields
    if (const auto [it, fresh] = id_line.emplace(f[0], k + 1); !fresh) {
      throw CollateInputError(where + ": run '" + f[0] + "' again (first on line " + std::to_string(it->second) +
                              "); a run counts once" + advice);
    }
    if (const auto [it, fresh] = pair_line.emplace(f[1] + "\n" + f[2], k + 1); !fresh) {
      throw CollateInputError(where + ": run " + f[2] + " of point " + f[1] + " again (first on line " +
                              std::to_string(it->second) + "); a run counts once" + advice);
    }
    if (!point_line.count(f[1])) {
      throw CollateInputError(where + ": point '" + f[1] + "' is not in points.csv" + advice);
    }
  }
}

bool run_complete(const fs::path& sweep_dir, const ManifestRow& row) { return read_run(sweep_dir, row).has_value(); }

// Every run the manifest names, read back by point; IncompleteSweep naming
// the runs missing or incomplete.
std::map<std::string, std::vector<RunValues>> read_sweep_runs(const fs::path& dir,
                                                               const std::vector<std::vector<std::string>>& manifest) {
  std::map<std::string, std::vector<RunValues>> by_point;
  std::vector<std::string> missing;
  for (std::size_t k = 1; k < manifest.size(); ++k) {
    const auto& f = manifest[k];
    if (f.size() != 5) throw IncompleteSweep("manifest.csv line " + std::to_string(k + 1) + " is malformed");
    const std::string where = (dir / "manifest.csv").string() + " line " + std::to_string(k + 1);
    ManifestRow row;
    try {
      const std::int64_t run = parse_int_field(f[2], where);
      if (run < 0 || run > std::numeric_limits<int>::max())
        throw OutputError(where + ": run index '" + f[2] + "' is out of range");
      row = ManifestRow{f[0], f[1], static_cast<int>(run), parse_uint_field(f[3], where), f[4]};
    } catch (const OutputError& e) {
      throw CollateInputError(std::string(e.what()) + " (the manifest is damaged; rerun the sweep with --force)");
    }
    const auto v = read_run(dir, row);
    if (!v) {
      missing.push_back(row.run_id);
      continue;
    }
    by_point[row.point].push_back(*v);
  }
  if (!missing.empty()) {
    std::string msg = std::to_string(missing.size()) + " of " + std::to_string(manifest.size() - 1) +
                      " runs are missing or incomplete in '" + dir.string() + "' (rerun the sweep to finish them): ";
    for (std::size_t k = 0; k < missing.size() && k < 20; ++k) msg += (k ? ", " : "") + missing[k];
    if (missing.size() > 20) msg += ", ...";
    throw IncompleteSweep(msg);
  }

  return by_point;
}

// plot.dat, the gnuplot scripts and the figures from `dat` (one line per
// point: x, group, B, its interval, I..., P...); an error text, or nullopt.
std::optional<std::string> plot_sweep(const fs::path& dir, const std::string& dat, const CollateOptions& options) {
  // One gnuplot data block per group (index i), in order of first appearance.
  // A variable whose values are not all numbers (channel specs, readings) is
  // categorical: its values become bars at 0, 1, 2, ... in order of first
  // appearance, labelled with the value, the groups side by side.
  std::vector<std::string> groups, categories;
  std::map<std::string, std::string> blocks;
  std::vector<std::array<std::string, 3>> rows;  // x, group, the values after them
  {
    std::istringstream lines(dat);
    std::string line;
    while (std::getline(lines, line)) {
      const auto tab = line.find('\t');
      const auto tab2 = line.find('\t', tab + 1);
      rows.push_back({line.substr(0, tab), line.substr(tab + 1, tab2 - tab - 1), line.substr(tab2)});
    }
  }
  const bool categorical = std::any_of(rows.begin(), rows.end(), [](const auto& r) {
    char* end = nullptr;
    const double v = std::strtod(r[0].c_str(), &end);
    return r[0].empty() || end != r[0].c_str() + r[0].size() || !std::isfinite(v);
  });
  for (const auto& [x, g, values] : rows) {
    if (!blocks.count(g)) groups.push_back(g);
    if (categorical) {
      auto at = std::find(categories.begin(), categories.end(), x);
      if (at == categories.end()) at = categories.insert(categories.end(), x);
      blocks[g] += std::to_string(at - categories.begin()) + "\t" + x + values + "\n";
    } else {
      blocks[g] += x + values + "\n";
    }
  }
  std::ostringstream data;
  for (const std::string& g : groups) data << "# " << g << "\n" << blocks[g] << "\n\n";
  write_file_atomic(dir / "plot.dat", data.str());
  const char* titles[] = {"blocks B", "inaccuracies I", "P = B / I"};
  for (const std::string ext : {"png", "svg"}) {
    std::ostringstream gp;
    if (!categorical) {
      gp << "# B, I and P against " << options.plot_x << ", mean with 95% bands, one line per group.\n"
         << "set terminal " << (ext == "png" ? "pngcairo" : "svg") << " size 1200,420 font ',9'\n"
         << gnuplot_output_lines("summary." + ext) << "set multiplot layout 1,3\nset grid\n"
         << "set xlabel " << gnuplot_quote(options.plot_x) << "\nset key top right font ',8'\n";
      for (int m = 0; m < 3; ++m) {
        const int c = 2 + 3 * m;
        gp << "set title " << gnuplot_quote(titles[m]) << "\nplot ";
        for (std::size_t g = 0; g < groups.size(); ++g) {
          gp << (g ? ", \\\n     " : "") << "'plot.dat' index " << g << " using 1:" << c + 1 << ":" << c + 2
             << " with filledcurves fs transparent solid 0.15 noborder lc " << g + 1 << " notitle, '' index " << g
             << " using 1:" << c << " with linespoints lw 2 pt 7 ps 0.5 lc " << g + 1 << " title "
             << gnuplot_quote(groups[g]);
        }
        gp << "\n";
      }
    } else {
      // Bars: one per value of the variable and group, the 95% interval as
      // error bars (x:y:ylow:yhigh:width); columns: index, value, then B, I
      // and P as above.
      const double slot = 0.8 / static_cast<double>(groups.size());
      gp << "# B, I and P for each " << options.plot_x << ", mean with 95% intervals, one bar per group.\n"
         << "set terminal " << (ext == "png" ? "pngcairo" : "svg") << " size 1100,1350 font ',9'\n"
         << gnuplot_output_lines("summary." + ext) << "set datafile separator '\\t'\n"
         << "set multiplot layout 3,1\nset grid ytics\nset lmargin 14\n"
         << "set xtics rotate by 20 right font ',8' nomirror\nset xrange [-0.6:"
         << core::format_number(static_cast<double>(categories.size()) - 0.4) << "]\nset yrange [0:*]\n"
         << "set style fill solid 0.45 noborder\n"
         // Headroom above the tallest bar for the key, which lies across the top.
         << "set offsets 0, 0, graph 0.22, 0\n"
         << "set xlabel " << gnuplot_quote(options.plot_x)
         << "\nset key inside top center horizontal opaque box font ',8'\n";
      for (int m = 0; m < 3; ++m) {
        const int c = 3 + 3 * m;
        gp << "set title " << gnuplot_quote(titles[m]) << "\nplot ";
        for (std::size_t g = 0; g < groups.size(); ++g) {
          const double offset = (static_cast<double>(g) - static_cast<double>(groups.size() - 1) / 2.0) * slot;
          gp << (g ? ", \\\n     " : "") << "'plot.dat' index " << g << " using ($1 + " << core::format_number(offset)
             << "):" << c << ":" << c + 1 << ":" << c + 2 << ":(" << core::format_number(slot * 0.9) << ")"
             << (g == 0 ? ":xtic(2)" : "")
             << " with boxerrorbars lc " << g + 1 << " title " << gnuplot_quote(groups[g]);
        }
        gp << "\n";
      }
    }
    gp << "unset multiplot\n";
    write_file_atomic(dir / ("summary_" + ext + ".gp"), gp.str());
  }
  if (!have_gnuplot()) {
    return "gnuplot not found: plots not drawn (the .gp scripts are written)";
  }
  for (const std::string ext : {"png", "svg"}) {
    if (auto err = run_gnuplot(dir, "summary_" + ext + ".gp", "summary." + ext)) return err;
  }
  return std::nullopt;
}

CollateOutcome collate_sweep(const fs::path& dir, const CollateOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw CollateInputError("'" + dir.string() + "' is not a sweep folder: " +
                            (fs::exists(dir, ec) ? "it is not a folder" : "no such folder"));
  }
  const auto manifest = read_csv(dir / "manifest.csv");
  const auto points = read_csv(dir / "points.csv");
  if (manifest.empty() || points.empty()) throw IncompleteSweep("'" + dir.string() + "': empty manifest");
  check_points_and_manifest(dir, points, manifest);
  const std::vector<std::string> vars(points.front().begin() + 1, points.front().end());
  if (!options.plot_x.empty() && std::find(vars.begin(), vars.end(), options.plot_x) == vars.end()) {
    std::string names;
    for (const std::string& v : vars) names += (names.empty() ? "" : ", ") + v;
    throw CollateInputError("cannot plot against '" + options.plot_x + "': not a variable of the sweep in '" +
                            dir.string() + "' (its variables: " + names + ")");
  }

  const std::map<std::string, std::vector<RunValues>> by_point = read_sweep_runs(dir, manifest);

  std::ostringstream csv, md;
  csv << "point";
  md << "| point";
  for (const std::string& v : vars) {
    csv << ',' << csv_quote(v);
    md << " | " << v;
  }
  csv << ",runs,B_mean,B_sd,B_ci_low,B_ci_high,I_mean,I_sd,I_ci_low,I_ci_high,P_mean,P_sd,P_ci_low,P_ci_high,"
         "B_mean_over_I_mean,delivery_ratio_mean\n";
  md << " | runs | blocks B | inaccuracies I | P = B / I | delivered / offered |\n|---";
  for (std::size_t k = 0; k < vars.size(); ++k) md << "|---";
  md << "|---|---|---|---|---|\n";
  std::ostringstream dat;  // for plots: one line per point
  for (std::size_t k = 1; k < points.size(); ++k) {
    const auto& p = points[k];
    static const std::vector<RunValues> kNone;
    const auto found = by_point.find(p[0]);
    const std::vector<RunValues>& runs = found == by_point.end() ? kNone : found->second;
    std::vector<double> b, i, perf, dr;
    for (const RunValues& r : runs) {
      dr.push_back(r.delivery_ratio);
      b.push_back(static_cast<double>(r.blocks));
      i.push_back(static_cast<double>(r.inaccuracies));
      perf.push_back(r.inaccuracies > 0 ? static_cast<double>(r.blocks) / static_cast<double>(r.inaccuracies)
                                        : std::numeric_limits<double>::quiet_NaN());
    }
    const core::Summary sb = core::summarize(b), si = core::summarize(i), sp = core::summarize(perf);
    const core::Summary sd = core::summarize(dr);
    csv << p[0];
    md << "| " << p[0];
    for (std::size_t j = 1; j < p.size(); ++j) {
      csv << ',' << csv_quote(p[j]);
      md << " | `" << table_cell(p[j]) << "`";
    }
    csv << ',' << runs.size();
    for (const core::Summary* s : {&sb, &si, &sp}) {
      csv << ',' << core::format_number(s->mean) << ',' << core::format_number(s->sd) << ','
          << core::format_number(s->ci_low) << ',' << core::format_number(s->ci_high);
    }
    csv << ',' << core::format_number(si.mean > 0 ? sb.mean / si.mean : std::numeric_limits<double>::quiet_NaN()) << ','
        << core::format_number(sd.mean) << '\n';
    md << " | " << runs.size() << " | " << mean_ci(sb, 1) << " | " << mean_ci(si, 1) << " | " << mean_ci(sp, 4)
       << " | " << (sd.n == 0 ? std::string("–") : fixed(sd.mean, 3)) << " |\n";
    // Plot data: x, group label, B, B lo, B hi, I..., P...
    if (!options.plot_x.empty()) {
      std::string x, group;
      for (std::size_t j = 0; j < vars.size(); ++j) {
        if (vars[j] == options.plot_x) x = p[j + 1];
        else group += (group.empty() ? "" : " ") + vars[j] + "=" + p[j + 1];
      }
      auto lo = [](const core::Summary& s) { return std::isnan(s.ci_low) ? s.mean : s.ci_low; };
      auto hi = [](const core::Summary& s) { return std::isnan(s.ci_high) ? s.mean : s.ci_high; };
      dat << x << '\t' << (group.empty() ? "all" : group) << '\t' << core::format_number(sb.mean) << '\t'
          << core::format_number(lo(sb)) << '\t' << core::format_number(hi(sb)) << '\t' << core::format_number(si.mean)
          << '\t' << core::format_number(lo(si)) << '\t' << core::format_number(hi(si)) << '\t'
          << core::format_number(sp.mean) << '\t' << core::format_number(lo(sp)) << '\t' << core::format_number(hi(sp))
          << '\n';
    }
  }
  md << "\nValues are mean ± half-width of the 95% Student-t confidence interval over runs.\n";
  write_file_atomic(dir / "summary.csv", csv.str());
  write_file_atomic(dir / "summary.md", md.str());
  write_diagnostics(dir, points, by_point);

  CollateOutcome outcome;
  outcome.markdown = md.str();
  if (options.plot_x.empty()) return outcome;
  outcome.plot_error = plot_sweep(dir, dat.str(), options);
  return outcome;
}

}  // namespace waggle::analysis
