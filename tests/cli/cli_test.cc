// End-to-end: the `waggle` binary's exit codes, messages and outputs. Long:
// each command's bad-input cases sit beside its good ones.

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_fixture.h"

namespace {

using namespace waggle_cli_test;

TEST_F(Cli, HelpAndVersion) {
  Result r = waggle("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("run"));
  EXPECT_THAT(r.out, HasSubstr("paper"));
  r = waggle("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("commit"));
  r = waggle("run --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("--jobs"));
}

TEST_F(Cli, UnknownCommandOrOptionIsOneLineAndExitTwo) {
  Result r = waggle("frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("unknown command 'frobnicate'"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  r = waggle("--frobnicate");
  EXPECT_EQ(r.code, 2);
  r = waggle("run scenarios/set9.ini --frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("frobnicate"));
  r = waggle("--log-level loud keys");
  EXPECT_EQ(r.code, 2);
}

TEST_F(Cli, KeysListsEveryKeyWithDefaults) {
  const Result r = waggle("keys");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("comm.beta_send"));
  EXPECT_THAT(r.out, HasSubstr("channel.spec"));
  EXPECT_THAT(r.out, HasSubstr("50000"));
}

TEST_F(Cli, ScenarioErrorsNameKeyFileAndLineAndRunNothing) {
  const std::string bad = write("bad.ini", "[comm]\nbeta_send = 0.3\nbeta_sned = 0.4\n");
  Result r = waggle("run " + q(bad) + " --out " + q(dir_ / "o"));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.ini:3"));
  EXPECT_THAT(r.err, HasSubstr("comm.beta_sned"));
  EXPECT_FALSE(fs::exists(dir_ / "o")) << "nothing may be written for a refused scenario";

  r = waggle("run scenarios/set9.ini --set comm.beta_send=2 --out " + q(dir_ / "o"));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("comm.beta_send"));
  EXPECT_THAT(r.err, HasSubstr("out of range"));

  r = waggle("run scenarios/set9.ini --channel 'range(2) | bernuolli(0.1)' --out " + q(dir_ / "o"));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("bernuolli"));
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

// --record-beliefs (output.record_beliefs) takes ids separated by commas or
// "all"; it refuses, naming the key and the reason and running nothing, an
// id out of range, an id twice, a word that is no id, and any robot under a
// controller that keeps no beliefs (crw). Two robots' beliefs are both
// recorded and read back.
TEST_F(Cli, RecordBeliefsTakesSeveralRobotsAndRefusesWhatItCannotRecord) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  const std::string run = "run " + q(sc) + " --runs 1 --ticks 40 --record rec.wgr --quiet --out " + q(dir_ / "o");
  const struct {
    const char* args;
    const char* reason;
  } refused[] = {
      {"--record-beliefs 16", "output.record_beliefs: robot 16 does not exist (robots.count = 16, ids 0..15)"},
      {"--record-beliefs 3,1,3", "output.record_beliefs: robot 3 is listed twice"},
      {"--record-beliefs 2,x", "output.record_beliefs: 'x' is not a robot id"},
      {"--record-beliefs 0 --set comm.controller=crw", "output.record_beliefs: the controller keeps no beliefs"},
      {"--record-beliefs all --set comm.controller=crw", "output.record_beliefs: the controller keeps no beliefs"},
  };
  for (const auto& c : refused) {
    SCOPED_TRACE(c.args);
    const Result r = waggle(run + " " + c.args);
    EXPECT_EQ(r.code, 2);
    EXPECT_THAT(r.err, HasSubstr(c.reason));
    EXPECT_THAT(r.err, HasSubstr("--record-beliefs"));  // where the value came from
    EXPECT_FALSE(fs::exists(dir_ / "o"));
  }
  Result r = waggle(run + " --set comm.controller=crw");  // crw recorded without beliefs
  EXPECT_EQ(r.code, 0) << r.err;
  fs::remove_all(dir_ / "o");

  r = waggle(run + " --record-beliefs 5,2");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string rec = (dir_ / "o" / "small" / "run_000" / "rec.wgr").string();
  r = waggle("view " + q(rec) + " --frame 40");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\"beliefs_of\":{\"5\":[["));
  EXPECT_THAT(r.out, HasSubstr("\"2\":[["));
  fs::remove_all(dir_ / "o");
  r = waggle(run + " --record-beliefs 4");  // one id, as before
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(slurp(rec), HasSubstr("\"belief_robot\":4,\"belief_robots\":[4]"));
}

TEST_F(Cli, RunWritesPerRunAndPerConditionOutputs) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  const fs::path out = dir_ / "o";
  const Result r = waggle("run " + q(sc) + " --out " + q(out) + " --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("| small | 4 |"));
  for (const char* f : {"runs.csv", "conditions.csv", "table.md", "blocks_over_time.csv", "small/run_000/series.csv",
                        "small/run_003/summary.json"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const std::string series = slurp(out / "small/run_000/series.csv");
  EXPECT_THAT(series, HasSubstr("tick,cum_blocks,int_blocks,cum_inaccuracies,int_inaccuracies"));
  EXPECT_EQ(std::count(series.begin(), series.end(), '\n'), 7) << "header + 6 intervals of 100 ticks";
  const std::string summary = slurp(out / "small/run_000/summary.json");
  for (const char* field : {"\"blocks\"", "\"inaccuracies\"", "\"performance\"", "\"seed\"", "\"waggle_commit\"",
                            "\"comm.beta_send\""}) {
    EXPECT_THAT(summary, HasSubstr(field));
  }
  EXPECT_THAT(slurp(out / "small/run_000/timing.json"), HasSubstr("\"events_per_second\""));
  // No temporary files are left behind.
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    EXPECT_THAT(e.path().string(), Not(HasSubstr(".tmp."))) << e.path();
  }
}

TEST_F(Cli, ResultsAreIdenticalAtAnyJobCount) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  ASSERT_EQ(waggle("run " + q(sc) + " --jobs 1 --quiet --out " + q(dir_ / "j1")).code, 0);
  ASSERT_EQ(waggle("run " + q(sc) + " --jobs 2 --quiet --out " + q(dir_ / "j2")).code, 0);
  for (const char* f : {"runs.csv", "conditions.csv", "table.md", "small/run_002/series.csv"}) {
    EXPECT_EQ(slurp(dir_ / "j1" / f), slurp(dir_ / "j2" / f)) << f;
  }
  // A different seed gives different runs.
  ASSERT_EQ(waggle("run " + q(sc) + " --seed 2 --quiet --out " + q(dir_ / "s2")).code, 0);
  EXPECT_NE(slurp(dir_ / "j1/runs.csv"), slurp(dir_ / "s2/runs.csv"));
}

// run.threads is no part of any output but timing.json: every other file of
// a run folder is byte-identical at 1, 2 and 4 threads (the split itself is
// tested in tests/experiment/threads_test.cc). Without the two-phase update,
// more than one thread is refused before anything runs.
TEST_F(Cli, OutputsAreByteIdenticalAtAnyThreadCount) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  for (const char* t : {"1", "2", "4"}) {
    ASSERT_EQ(waggle("run " + q(sc) + " --set run.update=two_phase --threads " + t + " --quiet --out " +
                     q(dir_ / (std::string("t") + t)))
                  .code,
              0);
  }
  std::size_t compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "t1")) {
    if (!e.is_regular_file() || e.path().filename() == "timing.json") continue;
    const fs::path rel = fs::relative(e.path(), dir_ / "t1");
    for (const char* t : {"t2", "t4"}) EXPECT_EQ(slurp(e.path()), slurp(dir_ / t / rel)) << t << "/" << rel;
    ++compared;
  }
  EXPECT_GT(compared, 8u);
  EXPECT_THAT(slurp(dir_ / "t4/small/run_000/timing.json"), HasSubstr("\"threads\": 4"));
  const auto r = waggle("run " + q(sc) + " --threads 2 --quiet --out " + q(dir_ / "seq"));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("run.update = two_phase"));
  EXPECT_FALSE(fs::exists(dir_ / "seq"));
}

// glibc on x86-64 picks FMA builds of exp, log, sin, cos and atan2 by CPU;
// GLIBC_TUNABLES can turn them off. Under run.math = portable none of those
// are called, so the run must not change; under libm it may (and on a CPU with
// FMA does, for this scenario and seed: the test says whether it saw that).
TEST_F(Cli, PortableMathDoesNotDependOnTheCLibrarysFmaChoice) {
  const std::string no_fma = "GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA,-AVX2,-FMA4 ";
  const std::string args = "run scenarios/set9.ini --reading text --set run.ticks=3000 --runs 1 --set "
                           "'channel.spec=bernoulli(0.1)' --quiet --set run.math=";
  auto runs_csv = [&](const std::string& env, const std::string& math, const std::string& name) {
    const fs::path out = dir_ / name;
    const Result r = waggle_env(env, args + math + " --out " + q(out));
    EXPECT_EQ(r.code, 0) << r.err;
    return slurp(out / "runs.csv");
  };
  const std::string portable = runs_csv("", "portable", "p_fma");
  ASSERT_FALSE(portable.empty());
  EXPECT_EQ(portable, runs_csv(no_fma, "portable", "p_nofma"));
  const std::string libm = runs_csv("", "libm", "l_fma");
  EXPECT_NE(portable, libm);  // a different run, as the fingerprint says
  std::cout << "libm runs " << (libm == runs_csv(no_fma, "libm", "l_nofma") ? "did not change" : "changed")
            << " without glibc's FMA builds\n";
}

TEST_F(Cli, ExistingOutputIsKeptWithoutForce) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  const fs::path out = dir_ / "o";
  fs::create_directories(out);
  std::ofstream(out / "precious.txt") << "keep me";
  Result r = waggle("run " + q(sc) + " --runs 1 --quiet --out " + q(out));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--force"));
  EXPECT_EQ(slurp(out / "precious.txt"), "keep me");
  // --force replaces only a folder waggle made (ForceRefusesFolderWithoutMarker).
  r = waggle("run " + q(sc) + " --runs 1 --quiet --force --out " + q(out));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(slurp(out / "precious.txt"), "keep me");
}

TEST_F(Cli, UnwritableOutputIsAClearError) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  std::ofstream(dir_ / "afile") << "x";
  Result r = waggle("run " + q(sc) + " --runs 1 --quiet --out " + q(dir_ / "afile"));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("afile"));
  r = waggle("run " + q(sc) + " --runs 1 --quiet --out " + q(dir_ / "afile" / "sub"));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("afile"));
}

TEST_F(Cli, CrowdWritesItsTablesAndRefusesBadInput) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  const fs::path out = dir_ / "crowd";
  const Result r = waggle("crowd " + q(sc) + " scenarios/silent.ini --runs 2 --ticks 600 --set robots.count=16 "
                          "--every 200 --quiet --out " + q(out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("| small | 2 |"));
  EXPECT_THAT(r.out, HasSubstr("| silent | 2 |"));
  EXPECT_EQ(slurp(out / "crowd.md"), r.out);
  const std::string csv = slurp(out / "crowd.csv");
  EXPECT_THAT(csv, HasSubstr("condition,tick,runs,target_crowd_mean,"));
  EXPECT_THAT(csv, HasSubstr("\nsmall,all,2,"));
  EXPECT_THAT(csv, HasSubstr("\nsmall,600,2,"));
  EXPECT_TRUE(fs::exists(out / ".waggle-output"));
  for (const char* bad : {"--radius 0", "--radius -1", "--radius nan", "--every 0"}) {
    const Result b = waggle("crowd " + q(sc) + " " + bad + " --out " + q(dir_ / "bad"));
    EXPECT_EQ(b.code, 2) << bad;
    EXPECT_FALSE(fs::exists(dir_ / "bad")) << bad;
  }
  const Result async = waggle("crowd " + q(sc) + " --set run.mode=async --out " + q(dir_ / "bad"));
  EXPECT_EQ(async.code, 2);
  EXPECT_THAT(async.err, HasSubstr("sync mode"));
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

TEST_F(Cli, PaperReportRegeneratesIdenticallyFromItsFiles) {
  const fs::path out = dir_ / "paper";
  const Result r = waggle("paper --suite tests/cli/small_suite.ini --runs 3 --ticks 300 --set robots.count=16 "
                          "--quiet --out " + q(out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("| set9 |"));
  EXPECT_THAT(r.out, HasSubstr("995.22")) << "the paper's value beside ours";
  for (const char* f :
       {"report.md", "table3.csv", "conditions.csv", "ratios.csv", "runs.csv", "blocks_over_time.csv"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const std::string report = slurp(out / "report.md"), table = slurp(out / "table3.csv");
  // Without --reading the paper is read as written, and the report says so;
  // a suite other than the paper's is part of the command too.
  EXPECT_THAT(report, HasSubstr("Made by `waggle paper --suite tests/cli/small_suite.ini --runs 3 --ticks 300"));
  EXPECT_THAT(report, HasSubstr("--reading text --set robots.count=16 --out "));
  fs::remove(out / "table3.csv");
  fs::remove(out / "conditions.csv");
  const std::string ratios = slurp(out / "ratios.csv");
  EXPECT_THAT(ratios, HasSubstr("condition,ratio,value,ci_low,ci_high,paper\nset9,b_rcs,"));
  EXPECT_THAT(ratios, HasSubstr(",1.5612763554216866\n")) << "the paper's B set9 / B RCS, 995.22 / 637.44";
  fs::remove(out / "ratios.csv");
  const Result again = waggle("paper --report-only --quiet --out " + q(out));
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(slurp(out / "report.md"), report) << "the report keeps the command that made the runs";
  EXPECT_EQ(slurp(out / "table3.csv"), table);
  EXPECT_TRUE(fs::exists(out / "conditions.csv"));
  EXPECT_EQ(slurp(out / "ratios.csv"), ratios);
  EXPECT_EQ(waggle("paper --report-only --out " + q(dir_ / "nothing")).code, 2);
}

TEST_F(Cli, ProseChecksAndRefreshesQuotedNumbers) {
  write("t.csv", "point,B_mean\np000,76.1\n");
  const std::string md = write("f.md", "B is <!--= t.csv[point=p000].B_mean ; .0 -->70<!--/--> blocks.\n");
  const Result stale = waggle("prose --check " + q(md));
  EXPECT_EQ(stale.code, 1);
  EXPECT_THAT(stale.out, HasSubstr("f.md:1: '70' should be '76'"));
  EXPECT_THAT(slurp(md), HasSubstr("-->70<!--/-->")) << "--check writes nothing";
  ASSERT_EQ(waggle("prose " + q(dir_.string())).code, 0) << "a folder means its .md files";
  EXPECT_EQ(slurp(md), "B is <!--= t.csv[point=p000].B_mean ; .0 -->76<!--/--> blocks.\n");
  EXPECT_EQ(waggle("prose --check " + q(md)).code, 0);
  write("g.md", "<!--= t.csv[point=p001].B_mean -->1<!--/-->\n");
  const Result bad = waggle("prose --check " + q((dir_ / "g.md").string()));
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("g.md:1: no row of t.csv matches [point=p001]"));
}

TEST_F(Cli, ClaimsTabulatesPaperFoldersAndRefusesWhatItCannotRead) {
  const fs::path out = dir_ / "paper";
  ASSERT_EQ(waggle("paper --suite tests/cli/small_suite.ini --runs 3 --ticks 300 --set robots.count=16 --quiet --out " +
                   q(out))
                .code,
            0);
  const Result r = waggle("claims " + q(out) + " again=" + q(out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("# The paper's claims under each reading\n", 0), 0u);
  EXPECT_THAT(r.out, HasSubstr("| paper (Table 3) | 50 per condition | holds (9/9) |"));
  EXPECT_THAT(r.out, HasSubstr("| paper | 3 per condition |"));
  EXPECT_THAT(r.out, HasSubstr("| again | 3 per condition |"));
  // --out writes the same text; it replaces a file it wrote, never another.
  const fs::path md = dir_ / "claims.md";
  ASSERT_EQ(waggle("claims " + q(out) + " --out " + q(md)).code, 0);
  EXPECT_THAT(slurp(md), HasSubstr("| paper | 3 per condition |"));
  ASSERT_EQ(waggle("claims x=" + q(out) + " --out " + q(md)).code, 0);
  EXPECT_THAT(slurp(md), HasSubstr("| x | 3 per condition |"));
  const std::string mine = write("notes.md", "my notes\n");
  const Result refused = waggle("claims " + q(out) + " --out " + q(mine));
  EXPECT_EQ(refused.code, 2);
  EXPECT_THAT(refused.err, HasSubstr("not written by `waggle claims`"));
  EXPECT_EQ(slurp(mine), "my notes\n");
  // Folders it cannot read: missing, without runs.csv, an unfinished paper, twice the same name.
  EXPECT_EQ(waggle("claims").code, 2);
  EXPECT_THAT(waggle("claims " + q(dir_ / "none")).err, HasSubstr("is not a folder"));
  fs::create_directories(dir_ / "empty");
  EXPECT_THAT(waggle("claims " + q(dir_ / "empty")).err, HasSubstr("not a `waggle paper` result folder"));
  fs::create_directories(dir_ / "running" / ".runs");
  EXPECT_THAT(waggle("claims " + q(dir_ / "running")).err, HasSubstr("is not finished"));
  EXPECT_THAT(waggle("claims " + q(out) + " " + q(out)).err, HasSubstr("two folders named 'paper'"));
  // A damaged number in runs.csv is an error naming the file and line, never a zero.
  std::string runs = slurp(out / "runs.csv");
  const auto line2 = runs.find('\n') + 1;
  std::size_t field = line2;
  for (int k = 0; k < 3; ++k) field = runs.find(',', field) + 1;  // B, the fourth field
  runs.insert(field, "?");
  { std::ofstream(out / "runs.csv") << runs; }
  const Result damaged = waggle("claims " + q(out));
  EXPECT_EQ(damaged.code, 2);
  EXPECT_THAT(damaged.err, HasSubstr("runs.csv line 2: '?"));
}

// --- Output folders: what --force may replace, and outputs that are what they claim. ---

// Runs `command` (shell words, `waggle` standing for the binary) in `cwd`,
// after `prefix` (e.g. a ulimit), with stdout and stderr captured in `scratch`.
Result shell_in(const fs::path& cwd, const fs::path& scratch, const std::string& prefix, const std::string& command) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  std::string cmd = "cd '" + cwd.string() + "' && " + prefix + " '" + WAGGLE_BINARY + "' " + command;
  cmd += " >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
  const int status = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// A failure while the runs write (not a refused scenario): the shell's file
// size limit of 2 blocks (1 or 2 KiB) lets the marker through and stops the
// first file that is larger (summary.json, the paper's report.md) with EFBIG.
const char* kFailLargeWrites = "trap '' XFSZ; ulimit -f 2;";

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

bool valid_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (len == 0 || i + len > s.size()) return false;
    std::uint32_t cp = len == 1 ? c : len == 2 ? (c & 0x1f) : len == 3 ? (c & 0x0f) : (c & 0x07);
    for (std::size_t k = 1; k < len; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if ((b & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (b & 0x3f);
    }
    const std::uint32_t min[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < min[len] || (cp >= 0xd800 && cp <= 0xdfff) || cp > 0x10ffff) return false;
    i += len;
  }
  return true;
}

// The text of a top-level or nested `"key": value` line of our JSON.
std::string json_value(const std::string& text, const std::string& key) {
  const std::string needle = "\"" + key + "\": ";
  const auto at = text.find(needle);
  if (at == std::string::npos) return "";
  const auto start = at + needle.size();
  std::string v = text.substr(start, text.find_first_of(",\n", start) - start);
  if (v.size() >= 2 && v.front() == '"') v = v.substr(1, v.size() - 2);
  return v;
}

TEST_F(Cli, ForceRefusesFolderWithoutMarker) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  const fs::path out = dir_ / "mine";
  fs::create_directories(out / "sub");
  std::ofstream(out / "precious.txt") << "keep me";
  std::ofstream(out / "sub" / "notes.md") << "and me";
  const Result r = waggle("run " + q(sc) + " --runs 1 --quiet --force --out " + q(out));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(out.string()));
  EXPECT_THAT(r.err, HasSubstr(".waggle-output"));
  EXPECT_EQ(slurp(out / "precious.txt"), "keep me");
  EXPECT_EQ(slurp(out / "sub" / "notes.md"), "and me");
  EXPECT_EQ(names_in(dir_), (std::vector<std::string>{"mine", "small.ini", "stderr.txt", "stdout.txt"}));
}

TEST_F(Cli, ForceRefusesCurrentFolder) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  const fs::path here = dir_ / "here";
  // A folder waggle made, so that only "current folder" can refuse it.
  ASSERT_EQ(waggle("run " + q(sc) + " --runs 1 --quiet --out " + q(here)).code, 0);
  std::ofstream(here / "notes.txt") << "written by hand";
  Result r = shell_in(here, dir_, "", "run " + q(sc) + " --runs 1 --quiet --force --out .");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("current folder"));
  EXPECT_EQ(slurp(here / "notes.txt"), "written by hand");
  // Nor a folder holding the current one.
  fs::create_directories(here / "deeper");
  r = shell_in(here / "deeper", dir_, "", "run " + q(sc) + " --runs 1 --quiet --force --out ..");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("current folder"));
  EXPECT_EQ(slurp(here / "notes.txt"), "written by hand");
}

TEST_F(Cli, ForceRefusesFolderHoldingInput) {
  const std::string base = std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini";
  const std::string sc = write("small.ini", small_scenario(base));
  const fs::path out = dir_ / "o";
  ASSERT_EQ(waggle("run " + q(sc) + " --runs 1 --quiet --out " + q(out)).code, 0);
  // The scenario itself inside the output folder.
  fs::copy_file(sc, out / "inside.ini");
  Result r = waggle("run " + q(out / "inside.ini") + " --runs 1 --quiet --force --out " + q(out));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(out.string()));
  EXPECT_THAT(r.err, HasSubstr("inside.ini"));
  EXPECT_TRUE(fs::exists(out / "inside.ini"));
  // Its base inside the output folder, the scenario outside.
  fs::remove(out / "inside.ini");
  fs::copy_file(base, out / "mybase.ini");
  const std::string outer = write("outer.ini", small_scenario("o/mybase.ini"));
  r = waggle("run " + q(outer) + " --runs 1 --quiet --force --out " + q(out));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("mybase.ini"));
  EXPECT_TRUE(fs::exists(out / "mybase.ini"));
  // A suite file inside the output folder.
  fs::remove(out / "mybase.ini");
  std::ofstream(out / "suite.ini") << "[suite]\nscenarios = ../small.ini\n";
  r = waggle("run " + q(out / "suite.ini") + " --runs 1 --quiet --force --out " + q(dir_ / "o" / "."));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("suite.ini"));
  EXPECT_TRUE(fs::exists(out / "suite.ini"));
  EXPECT_TRUE(fs::exists(out / "runs.csv")) << "the old results stay";
}

TEST_F(Cli, ForceKeepsOldResultsWhenNewRunFails) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  const fs::path out = dir_ / "o";
  ASSERT_EQ(waggle("run " + q(sc) + " --runs 2 --quiet --out " + q(out)).code, 0);
  const std::string runs = slurp(out / "runs.csv"), summary = slurp(out / "small/run_001/summary.json");
  ASSERT_FALSE(runs.empty());
  const Result r =
      shell_in(dir_, dir_, kFailLargeWrites, "run " + q(sc) + " --runs 2 --seed 9 --quiet --force --out o");
  EXPECT_NE(r.code, 0) << "the new run was to fail writing its summaries";
  EXPECT_EQ(slurp(out / "runs.csv"), runs);
  EXPECT_EQ(slurp(out / "small/run_001/summary.json"), summary);
  EXPECT_EQ(names_in(dir_), (std::vector<std::string>{"o", "small.ini", "stderr.txt", "stdout.txt"}))
      << "the staging folder is removed";
  // A run that succeeds replaces the folder whole, marker included.
  const Result ok = waggle("run " + q(sc) + " --runs 1 --seed 9 --quiet --force --out " + q(out));
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(slurp(out / "runs.csv"), runs);
  EXPECT_FALSE(fs::exists(out / "small/run_001")) << "no run of the old results is left";
  EXPECT_TRUE(fs::exists(out / ".waggle-output"));
  EXPECT_EQ(names_in(dir_), (std::vector<std::string>{"o", "small.ini", "stderr.txt", "stdout.txt"}));
}

TEST_F(Cli, PaperForceKeepsOldResultsWhenNewRunFails) {
  const std::string args = "paper --suite tests/cli/small_suite.ini --runs 3 --ticks 300 --set robots.count=16 --quiet";
  const fs::path out = dir_ / "paper";
  ASSERT_EQ(waggle(args + " --out " + q(out)).code, 0);
  const std::string report = slurp(out / "report.md");
  ASSERT_FALSE(report.empty());
  const Result r = shell_in(WAGGLE_SOURCE_DIR, dir_, kFailLargeWrites, args + " --seed 5 --force --out " + q(out));
  EXPECT_NE(r.code, 0) << "the new report was to fail";
  EXPECT_EQ(slurp(out / "report.md"), report);
  EXPECT_TRUE(fs::exists(out / "runs.csv"));
  EXPECT_EQ(names_in(dir_), (std::vector<std::string>{"paper", "stderr.txt", "stdout.txt"}));
  // The report of a successful --force run is written with its runs, into the new folder.
  const Result ok = waggle(args + " --seed 5 --force --out " + q(out));
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(slurp(out / "report.md"), report);
  EXPECT_THAT(slurp(out / "report.md"), HasSubstr("--seed 5"));
  EXPECT_EQ(names_in(dir_), (std::vector<std::string>{"paper", "stderr.txt", "stdout.txt"}));
}

TEST_F(Cli, SummaryJsonValidWithNonUtf8Description) {
  std::string text = small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini");
  text.insert(text.find("name = small"),
              "description = caf\xc3\xa9 \xff\xfe latin-1 \xe9, overlong \xc0\xaf, surrogate \xed\xa0\x80 end\n");
  const std::string sc = write("small.ini", text);
  const fs::path out = dir_ / "o";
  const Result r = waggle("run " + q(sc) + " --runs 1 --quiet --out " + q(out));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string summary = slurp(out / "small/run_000/summary.json");
  EXPECT_TRUE(valid_utf8(summary)) << summary;
  // Each ill-formed subpart becomes U+FFFD (written as UTF-8, EF BF BD).
  EXPECT_THAT(summary, HasSubstr("caf\xc3\xa9 \xef\xbf\xbd\xef\xbf\xbd latin-1 \xef\xbf\xbd, overlong "
                                 "\xef\xbf\xbd\xef\xbf\xbd, surrogate \xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd end\""));
  EXPECT_THAT(summary, HasSubstr(" end\""));
}

TEST_F(Cli, SummaryJsonIdenticalAcrossJobs) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  ASSERT_EQ(waggle("run " + q(sc) + " --jobs 1 --quiet --out " + q(dir_ / "j1")).code, 0);
  ASSERT_EQ(waggle("run " + q(sc) + " --jobs 2 --quiet --out " + q(dir_ / "j2")).code, 0);
  for (const char* run : {"run_000", "run_001", "run_002", "run_003"}) {
    const fs::path rel = fs::path("small") / run;
    EXPECT_EQ(slurp(dir_ / "j1" / rel / "summary.json"), slurp(dir_ / "j2" / rel / "summary.json")) << run;
    const std::string timing = slurp(dir_ / "j1" / rel / "timing.json");
    EXPECT_THAT(timing, HasSubstr("\"wall_seconds\"")) << run;
    EXPECT_THAT(timing, HasSubstr("\"events_per_second\"")) << run;
  }
  EXPECT_THAT(slurp(dir_ / "j1/small/run_000/summary.json"), Not(HasSubstr("wall_seconds")));
}

TEST_F(Cli, SummaryJsonRecordsBaseSeed) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  const fs::path out = dir_ / "o";
  ASSERT_EQ(waggle("run " + q(sc) + " --runs 2 --seed 7 --quiet --out " + q(out)).code, 0);
  const std::string summary = slurp(out / "small/run_001/summary.json");
  EXPECT_EQ(json_value(summary, "run.seed"), "7") << "config.run.seed is the base seed";
  // "seed" is the run's own seed, as runs.csv lists it (condition,run,seed,...).
  const std::string runs = slurp(out / "runs.csv");
  const auto line = runs.find("\nsmall,1,");
  ASSERT_NE(line, std::string::npos) << runs;
  const auto start = line + std::string("\nsmall,1,").size();
  EXPECT_EQ(json_value(summary, "seed"), runs.substr(start, runs.find(',', start) - start));
  EXPECT_NE(json_value(summary, "seed"), "7");
}

// A run whose world takes long to build and one tick to execute: the wall
// time covers both.
TEST_F(Cli, TimingWallSecondsCoversTheWholeRun) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  const fs::path out = dir_ / "o";
  const auto t0 = std::chrono::steady_clock::now();
  // One tick of 8,000 robots: placing them and building their radios and
  // memories is most of the process, so a clock that skipped set-up would
  // fall far short of it. (--max-memory none: the estimate is a worst case
  // in which every robot knows the whole arena.)
  const Result r = waggle("run " + q(sc) + " --runs 1 --ticks 1 --set robots.count=8000 --set arena.width=51 "
                          "--set arena.height=51 --set robots.start_x0=1 --set robots.start_x1=50 "
                          "--set robots.start_y0=1 --set robots.start_y1=50 --max-memory none --quiet --out " + q(out));
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.code, 0) << r.err;
  const double wall =
      std::strtod(json_value(slurp(out / "small/run_000/timing.json"), "wall_seconds").c_str(), nullptr);
  EXPECT_GT(wall, 0.3 * elapsed) << "wall_seconds " << wall << " for a process of " << elapsed << " s";
  EXPECT_LE(wall, elapsed);
}


// `channel sample --seed` takes a whole number in the seed's range and refuses
// anything else on one line (a negative one once wrapped round to 2^64 - 1).
TEST_F(Cli, ChannelSampleRefusesSeedsOutsideItsRange) {
  for (const char* bad : {"-1", "18446744073709551616", "1.5", "x", "''"}) {
    const Result r = waggle(std::string("channel sample ideal --packets 10 --seed ") + bad);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_THAT(r.err, HasSubstr("--seed must be a whole number from 0 to 18446744073709551615")) << bad;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.out, "") << bad;
  }
  for (const char* good : {"0", "18446744073709551615", "7"}) {
    const Result r = waggle(std::string("channel sample 'bernoulli(0.5)' --packets 100 --seed ") + good);
    EXPECT_EQ(r.code, 0) << good << ": " << r.err;
  }
  // Different seeds, different draws; the same seed, the same ones.
  const Result a = waggle("channel sample 'bernoulli(0.5)' --packets 1000 --seed 3");
  const Result b = waggle("channel sample 'bernoulli(0.5)' --packets 1000 --seed 3");
  const Result c = waggle("channel sample 'bernoulli(0.5)' --packets 1000 --seed 4");
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
}

// `channel sample` refuses a packet count beyond its cap before sampling, on one
// line naming --packets and the cap, and says that it does not apply collide.
TEST_F(Cli, ChannelSampleCapsPacketsAndSaysCollideIsNotApplied) {
  for (const char* n : {"99999999999", "100000001", "999999999999999999999999", "0", "-3", "12x"}) {
    const Result r = waggle(std::string("channel sample ideal --packets=") + n);
    EXPECT_EQ(r.code, 2) << n;
    EXPECT_THAT(r.err, HasSubstr("--packets")) << n;
    EXPECT_THAT(r.err, HasSubstr("100000000")) << n;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.out, "") << n;
  }
  Result r = waggle("channel sample ideal --packets 1000");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("packets 1000\n"));
  EXPECT_THAT(r.out, HasSubstr("delivered 1000\n"));
  EXPECT_THAT(r.out, Not(HasSubstr("collisions")));
  r = waggle("channel sample 'bernoulli(0.1) | collide(2ms)' --packets 100");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("collisions not sampled"));
  EXPECT_THAT(r.out, HasSubstr("collide(2ms)"));
  EXPECT_THAT(r.out, Not(HasSubstr("occlusion")));
  r = waggle("channel sample 'occlude | ideal' --packets 100");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("occlusion not sampled"));
  r = waggle("channel --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("collide stage is not applied"));
  EXPECT_THAT(r.out, HasSubstr("1 to 100000000"));
}

// waggle bench: a paper condition against its radio-free baseline, and at
// several swarm sizes at the paper's density (each in a child process).
TEST_F(Cli, BenchTimesAConditionAgainstItsBaselineAndAcrossSwarmSizes) {
  Result r = waggle("bench --ticks 30 --runs 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("ratio set9 / silent wall time: "));
  EXPECT_THAT(r.out, HasSubstr("set9 wall per 50,000-tick run: "));

  r = waggle("bench --scale --counts 32,128,1024 --ticks 20 --runs 1");
  ASSERT_EQ(r.code, 0) << r.err;
  int rows = 0;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) rows += line.starts_with("set9_") || line.starts_with("silent_");
  EXPECT_EQ(rows, 6);
  // 128 robots: the paper's arena itself; 1,024: 2.83 times as long, cells
  // coarsened to 0.3 m (226 cells wide), blocks capped at 255.
  EXPECT_THAT(r.out, HasSubstr("24.0 x 12.0   0.2     75"));
  EXPECT_THAT(r.out, HasSubstr("67.8 x 33.9   0.3    255"));
  EXPECT_THAT(r.out, HasSubstr("peak MB"));

  // --record: the paper's arena under the files and under text, then the
  // scale rows, into one CSV (the README's speed table).
  r = waggle("bench --record '" + (dir_ / "bench").string() + "' --counts 32 --ticks 20 --runs 1");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = slurp(dir_ / "bench" / "speed.csv");
  EXPECT_TRUE(csv.starts_with("case,condition,reading,robots,"));
  for (const char* row :
       {"\nset9,set9,files,128,24,12,0.2,75,20,1,", "\nsilent,silent,files,128,", "\nset9_text,set9,text,128,",
        "\nsilent_text,silent,text,128,", "\nset9_32,set9,files,32,", "\nsilent_32,silent,files,32,",
        "\nset9_ideal,set9,files,128,", "\nset9_exp1s,set9,files,128,", "\nset9_32_two_phase_t1,set9,files,32,",
        "\nset9_32_two_phase_t2,set9,files,32,"}) {
    EXPECT_THAT(csv, HasSubstr(row));
  }
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 11);

  // --threads: the two-phase update on 1 and N threads at each count.
  r = waggle("bench --threads 2 --counts 32 --ticks 20 --runs 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("set9_32_t1"));
  EXPECT_THAT(r.out, HasSubstr("set9_32_t2"));
  EXPECT_THAT(r.out, HasSubstr("32 robots: "));
  EXPECT_EQ(waggle("bench --threads 1").code, 2);

  for (const char* bad : {"0", "12,abc", "", "200000"}) {
    r = waggle(std::string("bench --scale --ticks 5 --counts '") + bad + "'");
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_THAT(r.err, HasSubstr("--counts")) << bad;
  }
}

// waggle bench --instructions: the workloads under callgrind, per robot-tick
// between two tick counts. The run itself needs valgrind, which cannot run a
// sanitised build; the usage errors need neither.
TEST_F(Cli, BenchInstructionsCountsPerRobotTickAndRefusesBadWindows) {
  for (const char* bad : {"3,1", "5", "a,b", "-1,4", "0,2000000"}) {
    const Result r = waggle(std::string("bench --instructions --window '") + bad + "'");
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_THAT(r.err, HasSubstr("--window")) << bad;
  }
  Result r = waggle("bench --instructions --ticks 10");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--window"));
  r = waggle("bench --against /bin/true");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--against applies to --instructions only"));
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "valgrind cannot run a sanitised build";
#else
  if (std::system("valgrind --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "no valgrind (apt-get install valgrind)";
  r = waggle("bench --instructions --window 2,4 --record '" + (dir_ / "instr").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = slurp(dir_ / "instr" / "instructions.csv");
  EXPECT_TRUE(csv.starts_with("case,condition,reading,robots,tick_from,tick_to,instructions_per_robot_tick\n"));
  for (const char* row :
       {"\nset9_text,set9,text,128,2,4,", "\nrcs_text,rcs,text,128,2,4,", "\nsilent_text,silent,text,128,2,4,",
        "\nset9,set9,files,128,2,4,", "\nrcs,rcs,files,128,2,4,", "\nsilent,silent,files,128,2,4,"}) {
    EXPECT_THAT(csv, HasSubstr(row));
  }
  // Every count is a positive number of instructions.
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  int rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    EXPECT_GT(std::stod(line.substr(line.rfind(',') + 1)), 100.0) << line;
  }
  EXPECT_EQ(rows, 6);
#endif
}

}  // namespace
