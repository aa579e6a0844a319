#include "experiment/replicate.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <sstream>

#include <boost/asio/post.hpp>
#include <boost/asio/thread_pool.hpp>
#include <nlohmann/json.hpp>

#include "core/number.h"
#include "core/rng.h"
#include "experiment/output.h"
#include "waggle/version.h"

namespace waggle::experiment {

using scenario::IniPurpose;
using scenario::KeySpec;
using scenario::key_table;
using scenario::ModelConfig;
using scenario::Scenario;

namespace fs = std::filesystem;

std::uint64_t replication_seed(std::uint64_t base_seed, const std::string& name, int index) {
  return core::stream_key(base_seed, "replication:" + name, static_cast<std::uint64_t>(index));
}

std::vector<RunSpec> plan_runs(const std::vector<Scenario>& scenarios, const fs::path& out_dir) {
  std::vector<RunSpec> specs;
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    for (int i = 0; i < scenarios[s].runs; ++i) {
      RunSpec spec;
      spec.scenario = s;
      spec.index = i;
      const Scenario& sc = scenarios[s];
      spec.seed = replication_seed(sc.model.run.seed, sc.seed_name.empty() ? sc.name : sc.seed_name, i);
      if (!out_dir.empty()) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "run_%03d", i);
        spec.dir = (out_dir / scenarios[s].name / buf).string();
      }
      specs.push_back(spec);
    }
  }
  return specs;
}

namespace {

RunResult run_spec(const Scenario& s, const RunSpec& spec, bool write_files, const std::atomic<bool>* stop,
                   double crowd_radius_m) {
  ModelConfig cfg = s.model;
  cfg.run.seed = spec.seed;
  RunOptions opts;
  opts.stop = stop;
  opts.crowd_radius_m = crowd_radius_m;
  bool made_dir = false;
  if (!spec.dir.empty() && write_files) {
    if (!s.pcap_path.empty()) opts.pcap_path = (fs::path(spec.dir) / s.pcap_path).string();
    if (!s.trace_path.empty()) opts.trace_path = (fs::path(spec.dir) / s.trace_path).string();
    if (!s.record_path.empty()) opts.record_path = (fs::path(spec.dir) / s.record_path).string();
    opts.record_every = s.record_every;
    opts.record_beliefs = scenario::belief_robots(s);
    if (!opts.pcap_path.empty() || !opts.trace_path.empty() || !opts.record_path.empty()) {
      std::error_code ec;
      made_dir = fs::create_directories(spec.dir, ec);
      if (ec) throw OutputError("cannot create run folder '" + spec.dir + "': " + ec.message());
    }
  }
  RunResult r;
  try {
    r = run_once(cfg, opts);  // r.wall_seconds covers building the world too
  } catch (...) {
    // Abandoned (an interrupt) or failed: its capture files are gone, and a
    // run folder made for them goes too, so no empty run_NNN is left.
    if (made_dir) {
      std::error_code ec;
      if (fs::is_empty(spec.dir, ec) && !ec) fs::remove(spec.dir, ec);
    }
    throw;
  }
  if (!spec.dir.empty() && write_files) {
    write_file_atomic(fs::path(spec.dir) / "series.csv", series_csv(r));
    // Timings differ between runs of the same seed, so they have their own
    // file and summary.json stays byte-identical at any --jobs.
    write_file_atomic(fs::path(spec.dir) / "timing.json", run_timing_json(s, spec, r));
    // The summary is written last: its presence marks the run complete.
    write_file_atomic(fs::path(spec.dir) / "summary.json", run_summary_json(s, spec, r));
  }
  return r;
}

}  // namespace

std::vector<RunRecord> execute(const std::vector<Scenario>& scenarios, const std::vector<RunSpec>& specs,
                               const ExecuteOptions& options) {
  std::vector<RunRecord> records(specs.size());
  std::mutex mu;
  std::exception_ptr first_error;
  std::size_t done = 0;
  std::atomic<bool> failed{false};
  {
    boost::asio::thread_pool pool(static_cast<std::size_t>(std::max(1, options.jobs)));
    for (std::size_t k = 0; k < specs.size(); ++k) {
      records[k].spec = specs[k];
      boost::asio::post(pool, [&, k] {
        if (failed.load()) return;
        if (options.stop != nullptr && options.stop->load()) return;
        try {
          RunResult r = run_spec(scenarios[specs[k].scenario], specs[k], options.write_run_files, options.stop,
                                 options.crowd_radius_m);
          std::lock_guard<std::mutex> lock(mu);
          records[k] = RunRecord{specs[k], std::move(r), true};
          if (options.on_record) options.on_record(records[k]);
          ++done;
          if (options.on_run_done) options.on_run_done(done, specs.size());
        } catch (const RunAbandoned&) {
          // An interrupt; the record stays incomplete.
        } catch (...) {
          std::lock_guard<std::mutex> lock(mu);
          if (!first_error) first_error = std::current_exception();
          failed.store(true);
        }
      });
    }
    pool.join();
  }
  if (first_error) std::rethrow_exception(first_error);
  return records;
}

std::size_t complete_runs(const std::vector<RunRecord>& records) {
  return static_cast<std::size_t>(
      std::count_if(records.begin(), records.end(), [](const RunRecord& r) { return r.complete; }));
}

ConditionStats condition_stats(const Scenario& s, const std::vector<const RunResult*>& runs) {
  ConditionStats c;
  c.name = s.name;
  c.description = s.description;
  c.runs = runs.size();
  std::vector<double> b, i, p;
  robots::CommCounters sum;
  for (const RunResult* r : runs) {
    b.push_back(static_cast<double>(r->blocks));
    i.push_back(static_cast<double>(r->inaccuracies));
    p.push_back(r->performance);
    sum += r->comm;
  }
  c.blocks = core::summarize(b);
  c.inaccuracies = core::summarize(i);
  c.performance = core::summarize(p);
  c.ratio_of_means = c.inaccuracies.mean > 0 ? c.blocks.mean / c.inaccuracies.mean
                                             : std::numeric_limits<double>::quiet_NaN();
  if (!runs.empty()) {
    const std::size_t rows = runs.front()->series.size();
    for (std::size_t k = 0; k < rows; ++k) {
      std::vector<double> v;
      for (const RunResult* r : runs) {
        if (k < r->series.size()) v.push_back(static_cast<double>(r->series[k].cum_blocks));
      }
      c.ticks.push_back(runs.front()->series[k].tick);
      c.cum_blocks.push_back(core::summarize(v));
    }
    const auto n = static_cast<std::uint64_t>(runs.size());
    for (const auto& f : robots::kCommCounterFields) f.of(c.comm_mean) = f.of(sum) / n;
  }
  return c;
}

std::vector<ConditionStats> condition_stats(const std::vector<Scenario>& scenarios,
                                            const std::vector<RunRecord>& records) {
  std::vector<ConditionStats> stats;
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    std::vector<const RunResult*> runs;
    for (const RunRecord& r : records) {
      if (r.spec.scenario == s) runs.push_back(&r.result);
    }
    stats.push_back(condition_stats(scenarios[s], runs));
  }
  return stats;
}

std::string series_csv(const RunResult& r) {
  std::ostringstream os;
  os << "tick";
  for (const auto& f : kIntervalRowFields) os << ',' << f.name;
  os << '\n';
  for (const IntervalRow& row : r.series) {
    os << row.tick;
    for (const auto& f : kIntervalRowFields) os << ',' << f.of(row);
    os << '\n';
  }
  return os.str();
}

namespace {

using Json = nlohmann::ordered_json;  // keys in insertion order

template <class S, std::size_t N>
Json counters_json(const core::U64Field<S> (&fields)[N], const S& c) {
  Json o = Json::object();
  for (const auto& f : fields) o[std::string(f.name)] = f.of(c);
  return o;
}

Json medium_json(const net::MediumCounters& c) {
  Json o = counters_json(net::kMediumCounterFields, c);
  Json by_stage = Json::object();
  for (const auto& [name, n] : c.lost_by_stage) by_stage[name] = n;
  o["lost_by_stage"] = std::move(by_stage);
  return o;
}

// A finite number, or null (JSON has no NaN).
Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// Two-space indents; ill-formed UTF-8 (a scenario file may hold any bytes)
// becomes U+FFFD, so the text is always valid JSON.
std::string dump(const Json& j) { return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n"; }

std::string hex64(std::uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

std::string run_fingerprint(const Scenario& s, std::uint64_t seed) {
  Scenario copy = s;
  copy.model.run.seed = seed;
  copy.source.clear();
  return hex64(core::stream_key(seed, to_ini(copy, IniPurpose::kFingerprint)));
}

std::string run_summary_json(const Scenario& s, const RunSpec& spec, const RunResult& r) {
  // The configuration as resolved from the files and the command line, so
  // run.seed is the base seed; "seed" is this run's seed derived from it.
  // Keys that never change a result (run.threads) go to timing.json, so a
  // summary is the same whatever the thread count.
  Json config = Json::object();
  for (const KeySpec& k : key_table()) {
    if (k.name == "scenario.base" || !k.in_fingerprint) continue;
    config[k.name] = k.get(s);
  }
  // Over the frames whose fate is decided: those still in flight at the end
  // are neither delivered nor lost.
  const std::uint64_t decided = r.medium.offered + r.medium.duplicated;
  const double delivery_ratio =
      decided > r.medium.in_flight
          ? static_cast<double>(r.medium.delivered) / static_cast<double>(decided - r.medium.in_flight)
          : std::numeric_limits<double>::quiet_NaN();
  Json o{{"scenario", s.name},
         {"source", s.source},
         {"reading", s.reading.empty() ? std::string("spec") : s.reading},
         {"run_index", spec.index},
         {"seed", std::to_string(spec.seed)},
         {"waggle_version", kVersion},
         {"waggle_commit", kGitCommit},
         {"blocks", r.blocks},
         {"inaccuracies", r.inaccuracies},
         {"performance", number(r.performance)},
         {"delivery_ratio", number(delivery_ratio)},
         {"comm", counters_json(robots::kCommCounterFields, r.comm)},
         {"trips", counters_json(robots::kTripCounterFields, r.trips)},
         {"medium", medium_json(r.medium)},
         {"events_executed", r.events_executed},
         {"robot_ticks", r.robot_ticks},
         {"outcome_hash", hex64(r.hash)},
         {"fingerprint", run_fingerprint(s, spec.seed)},
         {"config", std::move(config)}};
  return dump(o);
}

std::string run_timing_json(const Scenario& s, const RunSpec& spec, const RunResult& r) {
  const double wall = r.wall_seconds;
  const Json o{{"scenario", s.name},
               {"run_index", spec.index},
               {"seed", std::to_string(spec.seed)},
               {"threads", s.model.run.threads},
               {"wall_seconds", number(wall)},
               {"events_per_second", number(wall > 0 ? static_cast<double>(r.events_executed) / wall : 0.0)},
               {"robot_ticks_per_second", number(wall > 0 ? static_cast<double>(r.robot_ticks) / wall : 0.0)}};
  return dump(o);
}

std::string conditions_csv(const std::vector<ConditionStats>& stats) {
  std::ostringstream os;
  os << "condition,runs,B_mean,B_sd,B_ci_low,B_ci_high,I_mean,I_sd,I_ci_low,I_ci_high,"
        "P_mean,P_sd,P_ci_low,P_ci_high,P_runs_with_I0,B_mean_over_I_mean\n";
  for (const ConditionStats& c : stats) {
    os << c.name << ',' << c.runs;
    for (const core::Summary* s : {&c.blocks, &c.inaccuracies, &c.performance}) {
      os << ',' << core::format_number(s->mean) << ',' << core::format_number(s->sd) << ','
         << core::format_number(s->ci_low) << ',' << core::format_number(s->ci_high);
    }
    os << ',' << c.performance.n_nan << ',' << core::format_number(c.ratio_of_means) << '\n';
  }
  return os.str();
}

std::string conditions_markdown(const std::vector<ConditionStats>& stats) {
  std::ostringstream os;
  os << "| condition | runs | blocks B | inaccuracies I | P = B / I (mean of runs) | mean B / mean I |\n"
        "|---|---|---|---|---|---|\n";
  for (const ConditionStats& c : stats) {
    os << "| " << c.name << " | " << c.runs << " | " << mean_ci(c.blocks, 1) << " | " << mean_ci(c.inaccuracies, 1)
       << " | " << mean_ci(c.performance, 4) << " | " << fixed(c.ratio_of_means, 4) << " |\n";
  }
  os << "\nValues are mean ± half-width of the 95% Student-t confidence interval over runs.\n";
  return os.str();
}

std::string runs_csv(const std::vector<Scenario>& scenarios, const std::vector<RunRecord>& records) {
  std::ostringstream os;
  os << "condition,run,seed,B,I,P";
  for (const auto& f : robots::kCommCounterFields) {
    if (f.has(core::kInRunsCsv)) os << ',' << f.name;
  }
  for (const auto& f : net::kMediumCounterFields) {
    if (f.has(core::kInRunsCsv)) os << ",medium_" << f.name;
  }
  for (const auto& f : robots::kTripCounterFields) os << ',' << f.name;
  os << ",events,outcome_hash\n";
  for (const RunRecord& rec : records) {
    const RunResult& r = rec.result;
    os << scenarios[rec.spec.scenario].name << ',' << rec.spec.index << ',' << rec.spec.seed << ',' << r.blocks
       << ',' << r.inaccuracies << ',' << core::format_number(r.performance);
    for (const auto& f : robots::kCommCounterFields) {
      if (f.has(core::kInRunsCsv)) os << ',' << f.of(r.comm);
    }
    for (const auto& f : net::kMediumCounterFields) {
      if (f.has(core::kInRunsCsv)) os << ',' << f.of(r.medium);
    }
    for (const auto& f : robots::kTripCounterFields) os << ',' << f.of(r.trips);
    os << ',' << r.events_executed << ',' << hex64(r.hash) << '\n';
  }
  return os.str();
}

std::string blocks_over_time_csv(const std::vector<ConditionStats>& stats) {
  std::ostringstream os;
  os << "condition,tick,cum_blocks_mean,cum_blocks_ci_low,cum_blocks_ci_high\n";
  for (const ConditionStats& c : stats) {
    for (std::size_t k = 0; k < c.ticks.size(); ++k) {
      os << c.name << ',' << c.ticks[k] << ',' << core::format_number(c.cum_blocks[k].mean) << ','
         << core::format_number(c.cum_blocks[k].ci_low) << ',' << core::format_number(c.cum_blocks[k].ci_high) << '\n';
    }
  }
  return os.str();
}

}  // namespace waggle::experiment
