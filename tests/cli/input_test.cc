// Bad input is refused before anything is created, with exit 2 and a message
// naming the file and line (or the option) of the offending key; interrupts
// keep finished runs and remove partial files. Each test is named after the
// defect it guards against.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli/interrupt.h"
#include "cli_fixture.h"
#include "experiment/journal.h"
#include "experiment/runner.h"
#include "net/trace.h"
#include "scenario/feasibility.h"
#include "scenario/scenario.h"

namespace {

using namespace waggle_cli_test;
using waggle::scenario::ScenarioError;

class Input : public Cli {
 protected:
  std::string base() const { return std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"; }
  // A small scenario plus `extra` lines (e.g. "[arena]\ncell = 13\n").
  std::string scenario(const std::string& name, const std::string& extra) {
    return write(name, small_scenario(base()) + extra);
  }
  // Runs `args` and checks the refusal: exit 2, one line naming `where`,
  // and no output folder created.
  void expect_refused(const std::string& args, const std::string& where) {
    const fs::path out = dir_ / "out";
    const Result r = waggle(args + " --quiet --out " + q(out));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr(where));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << "an output folder was created for a refused command";
  }
};

// --- checks that ran after the output folder existed (exit 1, no key) ---

TEST_F(Input, ArenaNotWholeCellsIsRefusedBeforeOutput) {
  const std::string sc = scenario("c13.ini", "[arena]\ncell = 13\n");
  expect_refused("run " + q(sc),
                 "c13.ini:13 (arena.cell): arena: width_m and height_m must be whole multiples of cell_m");
}

TEST_F(Input, TooFewSourceCellsIsRefusedBeforeOutput) {
  const std::string sc =
      scenario("few.ini", "[arena]\nsource_x0 = 20\nsource_x1 = 20.4\nsource_y0 = 1\nsource_y1 = 2\n");
  expect_refused("run " + q(sc), "few.ini:16 (arena.source_y1): arena: the block distribution has 10 candidate "
                                 "cells, fewer than the 20 blocks");
}

TEST_F(Input, CrowdedStartRegionIsRefusedBeforeOutput) {
  const std::string sc = scenario("s.ini", "");
  expect_refused("run " + q(sc) + " --set robots.count=20000", "--set robots.count: robots: 20000 robots");
}

TEST_F(Input, HugeRobotRadiusIsRefusedBeforeOutput) {
  const std::string sc = scenario("r5.ini", "[robots]\nradius = 5\n");
  expect_refused("run " + q(sc), "r5.ini:13 (robots.radius): robots: 16 robots of radius 5 m would cover");
}

TEST_F(Input, BadSecondScenarioRunsNothing) {
  const std::string good = scenario("good.ini", "");
  const std::string bad = write("bad.ini", "[scenario]\nbase = " + base() + "\nname = bad\n[arena]\ncell = 13\n");
  expect_refused("run " + q(good) + " " + q(bad), "bad.ini:5");
}

TEST_F(Input, SweepDryRunRefusesAPointTheSweepCannotRun) {
  const std::string sw = write("sw.ini", "[scenario]\nbase = " + base() +
                                             "\nname = crowd\n[run]\nticks = 100\nruns = 1\n"
                                             "[sweep]\nrobots.count = 16, 20000\n");
  const Result r = waggle("sweep " + q(sw) + " --dry-run");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.err, HasSubstr("sweep variable robots.count: robots: 20000 robots"));
}

// Sweep points that share a world are checked once (FeasibilityMemo); a
// point whose world differs in one key is checked again.
TEST_F(Input, SweepPointsSharingAWorldAreCheckedOnceAndAChangedOneAgain) {
  const std::string sw =
      write("sw.ini", "[scenario]\nbase = " + base() +
                          "\nname = src\n[run]\nticks = 100\nruns = 1\n"
                          "[sweep]\ncomm.beta_send = 0.1, 0.2, 0.3\narena.source_x1 = 22.4, 20.05\n");
  const Result r = waggle("sweep " + q(sw) + " --dry-run");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.err, HasSubstr("sweep variable arena.source_x1: arena: the block distribution has 0 candidate cells"));
  const std::string ok = write("ok.ini", "[scenario]\nbase = " + base() +
                                             "\nname = src\n[run]\nticks = 100\nruns = 1\n"
                                             "[sweep]\ncomm.beta_send = 0.1, 0.2, 0.3\nrun.seed = 1, 2\n");
  EXPECT_EQ(waggle("sweep " + q(ok) + " --dry-run").code, 0);
}

TEST_F(Input, RunLengthOverflowIsRefused) {
  const std::string sc = scenario("s.ini", "");
  expect_refused("run " + q(sc) + " --ticks 100000000 --set run.tick_ms=3600000",
                 "--set run.tick_ms: run: run.ticks x run.tick_ms");
}

TEST_F(Input, ForgetBelowZeroRunFinishes) {
  const std::string sc = scenario("f.ini", "[memory]\nforget_below = 0\n");
  const Result r = waggle("run " + q(sc) + " --runs 1 --ticks 300 --quiet --out " + q(dir_ / "o"));
  EXPECT_EQ(r.code, 0) << r.err;
}

// --- memory ---

TEST_F(Input, MemoryEstimateRefusesOverTheLimit) {
  const std::string sc = scenario("big.ini",
                                  "[arena]\nwidth = 51.2\nheight = 51.2\n[robots]\nstart_x1 = 50\nstart_y1 = 50\n");
  expect_refused("run " + q(sc) + " --set robots.count=1152 --max-memory 1G",
                 "a run of 'small' needs about 1.6 GiB (1152 robots, a belief grid of 65536 cells each)");
  const Result r = waggle("run " + q(sc) + " --set robots.count=1152 --max-memory lots --out " + q(dir_ / "o2"));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--max-memory 'lots'"));
}

TEST(MemoryEstimate, GrowsWithTheBeliefGrid) {
  waggle::scenario::ModelConfig c;
  const std::uint64_t paper = waggle::scenario::estimate_run_bytes(c);
  c.arena.width_m = c.arena.height_m = 51.2;
  c.robots.count = 1152;
  const std::uint64_t big = waggle::scenario::estimate_run_bytes(c);
  // 1,152 dense 256 x 256 grids: measured 1.6 GB at the peak of such a run.
  EXPECT_GT(big, 1.4e9);
  EXPECT_LT(big, 1.9e9);
  EXPECT_LT(paper, 40e6);  // 128 grids of 7,200 cells
  c.comm.controller = "crw";  // no memory, no grid
  EXPECT_LT(waggle::scenario::estimate_run_bytes(c), 10e6);
}

// Item 7: a key given by its shorthand and by --set (or by two --set) is
// refused, not won silently by the last.
TEST_F(Input, AKeyGivenTwiceOnTheCommandLineIsRefused) {
  const std::string sc = scenario("s.ini", "");
  expect_refused("run " + q(sc) + " --ticks 100 --set run.ticks=150",
                 "run.ticks is given twice on the command line (--ticks 100, then --set run.ticks=150); give it once");
  expect_refused("run " + q(sc) + " --set comm.beta_send=0.3 --set comm.beta_send=0.6",
                 "comm.beta_send is given twice on the command line (--set comm.beta_send=0.3, then --set "
                 "comm.beta_send=0.6)");
  expect_refused("paper --suite tests/cli/small_suite.ini --runs 2 --set run.runs=3", "run.runs is given twice");
  expect_refused("sweep tests/cli/sweep_small.ini --set run.ticks=10 --set run.ticks=20", "run.ticks is given twice");
}

// Item 7: an arena made too narrow for its nest is blamed where the width
// was set, not on base.ini's nest_height.
TEST_F(Input, AnArenaTooSmallForItsNestBlamesTheArena) {
  const std::string sc = scenario("s.ini", "");
  expect_refused("run " + q(sc) + " --set arena.width=1", "--set arena.width: arena.nest: the nest rectangle must lie");
  expect_refused("run " + q(sc) + " --set arena.nest_width=100", "--set arena.nest_width: arena.nest:");
}

// Item 7: an --out that cannot be made (a 256-character name) leaves none of
// the parent folders it would have made.
TEST_F(Input, AnOutFolderThatCannotBeMadeLeavesNoParentBehind) {
  const std::string sc = scenario("s.ini", "");
  const fs::path out = dir_ / "made" / "sub" / std::string(256, 'x');
  const Result r = waggle("run " + q(sc) + " --runs 1 --ticks 10 --quiet --out " + q(out));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("cannot create output folder"));
  EXPECT_FALSE(fs::exists(dir_ / "made")) << "a parent folder was left behind";
}

// --- capture paths and names ---

TEST_F(Input, AbsoluteCapturePathIsRefused) {
  const std::string sc = scenario("s.ini", "");
  expect_refused("run " + q(sc) + " --pcap " + q(dir_ / "x.pcap"), "--pcap: output.pcap:");
}

TEST_F(Input, CapturePathEscapingTheRunFolderIsRefused) {
  const std::string sc = scenario("s.ini", "");
  expect_refused("run " + q(sc) + " --trace ../../x.csv", "--trace: output.trace: '../../x.csv' must be a file name");
  expect_refused("run " + q(sc) + " --trace sub/dir/x.csv", "--trace: output.trace:");
}

TEST_F(Input, CaptureNamedLikeARunFileIsRefused) {
  const std::string sc = scenario("s.ini", "");
  expect_refused("run " + q(sc) + " --pcap summary.json", "is a file every run writes itself");
  expect_refused("run " + q(sc) + " --pcap a.x --trace a.x", "give the two captures different names");
}

TEST_F(Input, ScenarioNamedDotDotIsRefused) {
  const std::string sc = scenario("s.ini", "");
  expect_refused("run " + q(sc) + " --set scenario.name=..", "--set scenario.name: scenario.name '..'");
}

// --- silently ignored input ---

TEST_F(Input, FolderAsScenarioIsRefused) {
  fs::create_directories(dir_ / "folder.ini");
  expect_refused("run " + q(dir_ / "folder.ini"), "is a folder, not a scenario file");
}

TEST_F(Input, FolderAsBaseIsRefused) {
  fs::create_directories(dir_ / "b");
  const std::string sc = write("s.ini", "[scenario]\nbase = b\n");
  expect_refused("run " + q(sc), "s.ini:2: scenario.base:");
}

TEST_F(Input, BaseNameTooLongForTheFileSystemIsAnInputError) {
  // fs::exists threw filesystem_error ("File name too long") out of the loader.
  const std::string sc = write("s.ini", "[scenario]\nbase = " + std::string(300, 'x') + ".ini\n");
  expect_refused("run " + q(sc), "s.ini:2: scenario.base: no such file");
  const std::string suite = write("suite.ini", "[suite]\nscenarios = " + std::string(300, 'y') + ".ini\n");
  expect_refused("run " + q(suite), "suite.scenarios: no such file");
  const std::string sw = write("sw.ini", "[scenario]\nbase = " + std::string(300, 'z') +
                                             ".ini\n[sweep]\ncomm.beta_send = 0.1, 0.2\n");
  const Result r = waggle("sweep " + q(sw) + " --dry-run");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("no such base file"));
}

TEST_F(Input, OverridingTheBaseIsRefused) {
  const std::string sc = scenario("s.ini", "");
  expect_refused("run " + q(sc) + " --set scenario.base=missing.ini", "--set scenario.base:");
}

TEST_F(Input, DuplicateKeyIsRefused) {
  const std::string sc = scenario("dup.ini", "[comm]\nbeta_send = 0.1\nbeta_send = 0.2\n");
  expect_refused("run " + q(sc), "dup.ini:14: 'comm.beta_send' is given twice (first on line 13)");
}

// --- smaller ---

TEST_F(Input, NegativeSeedOptionIsRefusedLikeTheKey) {
  const std::string sc = scenario("s.ini", "");
  expect_refused("run " + q(sc) + " --seed -1", "--seed: run.seed: expected a non-negative integer, got '-1'");
  expect_refused("run " + q(sc) + " --runs 1x", "--runs: run.runs: expected an integer");
}

TEST(ScenarioKeys, StaleQuantizedTakesOnlyTrueOrFalse) {
  waggle::scenario::Scenario s;
  EXPECT_THROW(waggle::scenario::apply_overrides(s, {"comm.stale_quantized=1"}), ScenarioError);
  EXPECT_THROW(waggle::scenario::apply_overrides(s, {"comm.stale_quantized=yes"}), ScenarioError);
  waggle::scenario::apply_overrides(s, {"comm.stale_quantized=true"});
  EXPECT_TRUE(s.model.comm.stale_quantized);
}

TEST(ScenarioKeys, TextValuesThatAFileCannotHoldAreRefused) {
  // Found by the scenario fuzz target: --set output.pcap='# x' was accepted,
  // and the scenario written back (to_ini) read as an empty capture name.
  waggle::scenario::Scenario s;
  EXPECT_THROW(waggle::scenario::apply_overrides(s, {"output.pcap=# Study"}), ScenarioError);
  EXPECT_THROW(waggle::scenario::apply_overrides(s, {"scenario.description=a # b"}), ScenarioError);
  EXPECT_THROW(waggle::scenario::apply_overrides(s, {"scenario.description=a\tb"}), ScenarioError);
  waggle::scenario::apply_overrides(s, {"scenario.description=fine, with spaces"});
  EXPECT_EQ(s.description, "fine, with spaces");
}

TEST_F(Input, BadChannelOptionBlamesTheOption) {
  const std::string sc = scenario("s.ini", "");
  const Result r = waggle("run " + q(sc) + " --channel foo --quiet --out " + q(dir_ / "o"));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("waggle run: --channel: channel.spec: bad channel spec: unknown stage"));
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

TEST_F(Input, ByteOrderMarkIsSkipped) {
  const std::string sc = write("bom.ini", "\xEF\xBB\xBF" + small_scenario(base()));
  const Result r = waggle("run " + q(sc) + " --runs 1 --ticks 100 --quiet --out " + q(dir_ / "o"));
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(Input, NulByteIsRefusedWithItsLine) {
  std::string text = small_scenario(base()) + "[comm]\nbeta_send = 0.";
  text.push_back('\0');
  text += "5\n";
  const std::string sc = write("nul.ini", text);
  expect_refused("run " + q(sc), "nul.ini:13: holds a NUL byte");
}

TEST_F(Input, EchoedGarbageIsCutAndEscaped) {
  const std::string sc = write("junk.ini", "[comm]\n" + std::string(100000, 'k') + "\x01\x1b[31m = 1\n");
  const Result r = waggle("run " + q(sc) + " --quiet --out " + q(dir_ / "o"));
  EXPECT_EQ(r.code, 2);
  EXPECT_LT(r.err.size(), 400u) << "a 100 kB key was echoed whole";
  EXPECT_THAT(r.err, HasSubstr(" bytes)"));
  const std::string bin = write("bin.ini", "\x01\x02\x7f\xff\xfe garbage\n");
  const Result b = waggle("run " + q(bin) + " --quiet --out " + q(dir_ / "o"));
  EXPECT_EQ(b.code, 2);
  for (char c : b.err) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 && c != '\n') << b.err;
  EXPECT_THAT(b.err, HasSubstr("\\x01\\x02\\x7f\\xff\\xfe"));
}

TEST_F(Input, OversizedScenarioFileIsRefused) {
  const std::string sc = write("huge.ini", "# " + std::string(2 << 20, 'x') + "\n");
  expect_refused("run " + q(sc), "is too large for a scenario file");
}

// --- interrupts ---

// Starts waggle with `args` from the source tree; returns its pid.
pid_t spawn(const std::string& args, const fs::path& err) {
  const std::string cmd = "cd '" + std::string(WAGGLE_SOURCE_DIR) + "' && exec '" + WAGGLE_BINARY + "' " + args +
                          " >/dev/null 2>'" + err.string() + "' </dev/null";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

bool wait_for(const std::function<bool()>& ready, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return ready();
}

TEST_F(Input, InterruptAbandonsRunsInFlightAndRemovesPartialFiles) {
  const std::string sc = scenario("long.ini", "");
  const fs::path out = dir_ / "o";
  const fs::path partial = out / "small/run_000/links.csv.partial";
  const pid_t pid = spawn("run " + q(sc) + " --ticks 400000 --jobs 1 --trace links.csv --quiet --out " + q(out),
                          dir_ / "err");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_for([&] { return fs::exists(partial); }, 60)) << slurp(dir_ / "err");
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the first interrupt";
  EXPECT_EQ(WEXITSTATUS(status), waggle::cli::kInterruptedExit);
  const std::string err = slurp(dir_ / "err");
  EXPECT_THAT(err, HasSubstr("interrupted: 0 of 4 runs complete"));
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    EXPECT_THAT(e.path().string(), Not(HasSubstr(".partial"))) << e.path();
    EXPECT_THAT(e.path().string(), Not(HasSubstr(".tmp"))) << e.path();
  }
  EXPECT_FALSE(fs::exists(out / "table.md")) << "tables of an interrupted command";
  // Item 7: no empty run folder is left for the runs that were abandoned.
  EXPECT_FALSE(fs::exists(out / "small/run_000")) << "an empty run folder";
}

// An interrupted `waggle paper` keeps a journal of its finished runs; the same
// command run again makes only the rest, and its tables equal those of a run
// that was never interrupted.
TEST_F(Input, InterruptedPaperResumesToTheSameTables) {
  const std::string args =
      "paper --suite tests/cli/small_suite.ini --runs 40 --ticks 300 --set robots.count=16 --jobs 1 --quiet";
  const fs::path whole = dir_ / "whole", part = dir_ / "part";
  ASSERT_EQ(waggle(args + " --out " + q(whole)).code, 0);

  const pid_t pid = spawn(args + " --out " + q(part), dir_ / "err");
  ASSERT_GT(pid, 0);
  const auto journalled = [&] {
    std::error_code ec;
    if (!fs::is_directory(part / ".runs", ec)) return std::size_t{0};
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(part / ".runs", ec)) n += e.path().extension() == ".run";
    return n;
  };
  ASSERT_TRUE(wait_for([&] { return journalled() >= 3; }, 60)) << slurp(dir_ / "err");
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), waggle::cli::kInterruptedExit) << "the 80 runs ended before the interrupt";
  EXPECT_THAT(slurp(dir_ / "err"), HasSubstr("the same command resumes the rest"));
  EXPECT_FALSE(fs::exists(part / "runs.csv"));
  const std::size_t kept = journalled();
  ASSERT_GE(kept, 3u);
  ASSERT_LT(kept, 80u);

  const Result again = waggle("paper --suite tests/cli/small_suite.ini --runs 40 --ticks 300 --set robots.count=16 "
                              "--jobs 2 --out " + q(part));
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_THAT(again.err, HasSubstr("resuming in"));
  EXPECT_THAT(again.err, HasSubstr(std::to_string(kept) + " of 80 runs already complete"));
  for (const char* f : {"runs.csv", "blocks_over_time.csv", "table3.csv", "conditions.csv"}) {
    EXPECT_EQ(slurp(part / f), slurp(whole / f)) << f;
  }
  EXPECT_FALSE(fs::exists(part / ".runs")) << "the journal is removed once the tables are written";
  // A finished folder is not resumed: a second run needs --force.
  EXPECT_EQ(waggle(args + " --out " + q(part)).code, 2);
}

// Item 5: damaged bookkeeping (runs.csv, manifest.csv, points.csv, a paper's
// journal) is refused with the file, line and why (exit 2), never averaged
// and never rerun silently.
TEST_F(Input, DamagedBookkeepingIsRefusedWithTheFileAndLine) {
  const std::string args =
      "paper --suite tests/cli/small_suite.ini --runs 3 --ticks 200 --set robots.count=16 --jobs 2 --quiet";
  const fs::path paper = dir_ / "paper";
  ASSERT_EQ(waggle(args + " --out " + q(paper)).code, 0);
  const std::string runs = slurp(paper / "runs.csv");
  const auto line = [&](int n) {  // the n-th line of runs.csv, 1-based, with its newline
    std::size_t at = 0;
    for (int k = 1; k < n; ++k) at = runs.find('\n', at) + 1;
    return runs.substr(at, runs.find('\n', at) + 1 - at);
  };
  const auto refused = [&](const std::string& table, const std::string& why) {
    std::ofstream(paper / "runs.csv", std::ios::trunc) << table;
    for (const std::string& cmd : {"claims " + q(paper), args + " --report-only --out " + q(paper)}) {
      const Result r = waggle(cmd);
      EXPECT_EQ(r.code, 2) << cmd << "\n" << r.err;
      EXPECT_THAT(r.err, HasSubstr((paper / "runs.csv").string() + " line ")) << cmd;
      EXPECT_THAT(r.err, HasSubstr(why)) << cmd;
    }
  };
  refused(runs + line(2), "line 8: run 0 of set9 again (first on line 2)");
  std::string negative = runs;
  {
    std::string l = line(4);  // set9,2,<seed>,<B>,...
    std::size_t c = 0;
    for (int k = 0; k < 3; ++k) c = l.find(',', c) + 1;
    l = l.substr(0, c) + "-3" + l.substr(l.find(',', c));
    negative.replace(negative.find(line(4)), line(4).size(), l);
  }
  refused(negative, "line 4: B and I count blocks and inaccuracies and cannot be negative");
  {
    std::string l = line(5);
    std::size_t c = 0;
    for (int k = 0; k < 3; ++k) c = l.find(',', c) + 1;
    std::string nan = runs;
    nan.replace(nan.find(l), l.size(), l.substr(0, c) + "nan" + l.substr(l.find(',', c)));
    refused(nan, "line 5: 'nan' is not an integer");
  }
  refused(runs.substr(0, runs.size() - line(7).size()) + "set9,1,1,1,1\n", "line 7: 5 fields where the header has");
  refused(runs.substr(0, runs.find(line(3))) + runs.substr(runs.find(line(3)) + line(3).size()),
          "line 3: set9 has run 2 but no run 1");
  std::ofstream(paper / "runs.csv", std::ios::trunc) << runs;
  EXPECT_EQ(waggle("claims " + q(paper)).code, 0) << "the table as written";

  // A sweep's manifest and points.
  const fs::path sweep = dir_ / "sweep";
  ASSERT_EQ(waggle("sweep tests/cli/sweep_small.ini --quiet --out " + q(sweep)).code, 0);
  const std::string manifest = slurp(sweep / "manifest.csv"), points = slurp(sweep / "points.csv");
  const auto collate_refused = [&](const std::string& why) {
    const Result r = waggle("collate " + q(sweep));
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr(why));
  };
  const std::string first_run =
      manifest.substr(manifest.find('\n') + 1, manifest.find('\n', manifest.find('\n') + 1) - manifest.find('\n'));
  std::ofstream(sweep / "manifest.csv", std::ios::trunc) << manifest << first_run;
  collate_refused((sweep / "manifest.csv").string() + " line " +
                  std::to_string(std::count(manifest.begin(), manifest.end(), '\n') + 1) +
                  ": run 'p000_r000' again (first on line 2)");
  std::ofstream(sweep / "manifest.csv", std::ios::trunc) << manifest;
  const char elf[] = "\x7f" "ELF\x02\x01\x01\0\0\n\x03\0>\0";  // the start of a binary
  std::ofstream(sweep / "points.csv", std::ios::trunc | std::ios::binary) << std::string(elf, sizeof elf - 1);
  collate_refused((sweep / "points.csv").string() + " line 1: not a sweep's points table");
  std::ofstream(sweep / "points.csv", std::ios::trunc) << points.substr(0, points.rfind('\n', points.size() - 2) + 1);
  collate_refused("is not in points.csv");
  std::ofstream(sweep / "points.csv", std::ios::trunc) << points;
  EXPECT_EQ(waggle("collate " + q(sweep)).code, 0);

  // A paper's journal: an entry edited after it was written stops the resume.
  fs::remove(paper / "runs.csv");
  fs::create_directories(paper / ".runs");
  waggle::experiment::RunResult r;
  r.blocks = 27;
  std::string entry = waggle::experiment::encode_run(r, "0123456789abcdef");
  entry.replace(entry.find("result 27"), 9, "result 99");
  std::ofstream(paper / ".runs" / "set9.r0.run", std::ios::binary) << entry;
  const Result resumed = waggle(args + " --out " + q(paper));
  EXPECT_EQ(resumed.code, 2) << resumed.err;
  EXPECT_THAT(resumed.err, HasSubstr("cannot resume: " + (paper / ".runs" / "set9.r0.run").string() + ":"));
  EXPECT_THAT(resumed.err, HasSubstr("checksum mismatch"));
  EXPECT_FALSE(fs::exists(paper / "runs.csv")) << "nothing published from a damaged journal";
}

// Item 7: the second interrupt, which ends the process at once, first removes
// the capture files still being written (tx.pcap.partial was left behind).
TEST(Interrupt, SecondSignalRemovesTheFilesStillBeingWritten) {
  const fs::path dir = fs::temp_directory_path() / ("waggle_second_signal_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    waggle::net::PcapWriter pcap((dir / "tx.pcap").string());
    waggle::net::TraceWriter trace((dir / "links.csv").string());
    if (!fs::exists(dir / "tx.pcap.partial") || !fs::exists(dir / "links.csv.partial")) ::_exit(5);
    waggle::cli::install_interrupt_handler();
    ::raise(SIGINT);
    ::raise(SIGINT);
    ::_exit(4);  // not reached
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit code " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGINT);
  EXPECT_FALSE(fs::exists(dir / "tx.pcap.partial"));
  EXPECT_FALSE(fs::exists(dir / "links.csv.partial"));
  EXPECT_FALSE(fs::exists(dir / "tx.pcap")) << "nothing half-written under the final name";
  fs::remove_all(dir);
}

TEST(Interrupt, SecondSignalEndsTheProcessAtOnce) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::atomic<bool>& stop = waggle::cli::install_interrupt_handler();
    ::raise(SIGINT);
    if (!stop.load()) ::_exit(3);  // the first signal must only set the flag
    ::raise(SIGINT);
    ::_exit(4);  // not reached: the second is the default action
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit code " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGINT);
}

}  // namespace
