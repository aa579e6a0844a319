#include "scenario/sweep.h"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "analysis/collate.h"

namespace waggle::experiment {
namespace {

using namespace scenario;
using namespace analysis;

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

TEST(SweepValues, RangesIncludeTheEndAndPrintCleanly) {
  EXPECT_THAT(expand_values("0..0.3 step 0.1"), ElementsAre("0", "0.1", "0.2", "0.3"));
  EXPECT_THAT(expand_values("1..3"), ElementsAre("1", "2", "3"));
  EXPECT_THAT(expand_values("0.5..4 step 0.5").size(), 8u);
  EXPECT_THAT(expand_values("2..2 step 1"), ElementsAre("2"));
}

TEST(SweepValues, ListsSplitOutsideParenthesesAndQuotes) {
  EXPECT_THAT(expand_values("utility, rcs ,silent"), ElementsAre("utility", "rcs", "silent"));
  EXPECT_THAT(expand_values("ideal, range(2) | gilbert(loss=0.3, burst=5)"),
              ElementsAre("ideal", "range(2) | gilbert(loss=0.3, burst=5)"));
  EXPECT_THAT(expand_values("'a, b', c"), ElementsAre("a, b", "c"));
}

TEST(SweepValues, BadRangesAreRefused) {
  EXPECT_THROW(expand_values("1..0 step 0.1"), std::invalid_argument);   // empty
  EXPECT_THROW(expand_values("0..1 step 0"), std::invalid_argument);     // bad step
  EXPECT_THROW(expand_values("0..1 step -1"), std::invalid_argument);
  EXPECT_THROW(expand_values("a..1"), std::invalid_argument);
  EXPECT_THROW(expand_values("a,,b"), std::invalid_argument);
  EXPECT_THROW(expand_values(""), std::invalid_argument);
}

class SweepFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("waggle_sweep_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& text) {
    const fs::path p = dir_ / "s.ini";
    std::ofstream(p) << "[scenario]\nbase = " << WAGGLE_SOURCE_DIR << "/scenarios/base.ini\nname = s\n" << text;
    return p.string();
  }
  std::string error_of(const std::string& text) {
    try {
      load_sweep(write(text));
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(SweepFiles, ReadingIsASweepVariableOrAnOptionNotBoth) {
  const std::string readings = std::string(WAGGLE_SOURCE_DIR) + "/scenarios/readings/";
  const std::string file =
      write("[sweep]\nreading = " + readings + "spec.ini, " + readings + "text.ini\ncomm.beta_send = 0.3, 0.9\n");
  const Sweep sw = load_sweep(file);
  ASSERT_EQ(sw.points.size(), 4u);
  EXPECT_EQ(sw.points[0].scenario.model.memory.empty_tau, EmptyTau::kZero);
  EXPECT_EQ(sw.points[2].scenario.model.memory.empty_tau, EmptyTau::kObserved);
  EXPECT_EQ(sw.points[2].scenario.model.comm.beta_send, 0.3);
  // --reading applies to every point; against a list of readings it is refused.
  const Sweep all = load_sweep(write("[sweep]\ncomm.beta_send = 0.3, 0.9\n"), {}, readings + "text.ini");
  EXPECT_EQ(all.points[1].scenario.model.memory.empty_tau, EmptyTau::kObserved);
  const std::string both =
      write("[sweep]\nreading = " + readings + "spec.ini, " + readings + "text.ini\ncomm.beta_send = 0.3, 0.9\n");
  EXPECT_THROW(load_sweep(both, {}, readings + "text.ini"), ScenarioError);
  // A file's single reading (a study's default) gives way to --reading, and
  // the point's assignment says which one ran.
  const std::string one = write("[sweep]\nreading = " + readings + "text.ini\ncomm.beta_send = 0.3, 0.9\n");
  EXPECT_EQ(load_sweep(one).points[0].scenario.model.memory.empty_tau, EmptyTau::kObserved);
  const Sweep as_spec = load_sweep(one, {}, readings + "spec.ini");
  EXPECT_EQ(as_spec.points[0].scenario.model.memory.empty_tau, EmptyTau::kZero);
  EXPECT_EQ(as_spec.points[1].assignment.front(),
            (std::pair<std::string, std::string>("reading", readings + "spec.ini")));
  // The overrides still come last.
  const Sweep over = load_sweep(write("[sweep]\ncomm.beta_send = 0.3, 0.9\n"), {"memory.empty_tau=zero"},
                                readings + "text.ini");
  EXPECT_EQ(over.points[0].scenario.model.memory.empty_tau, EmptyTau::kZero);
}

TEST_F(SweepFiles, GridIsTheProductLastVaryingFastest) {
  const Sweep sw = load_sweep(write("[channel]\nspec = bernoulli(${loss})\n[sweep]\nloss = 0, 0.5\n"
                                    "comm.controller = utility, rcs, silent\n"));
  ASSERT_EQ(sw.points.size(), 6u);
  EXPECT_EQ(sw.points[1].scenario.model.comm.controller, "rcs");
  EXPECT_EQ(sw.points[1].scenario.model.channel.spec, "bernoulli(0)");
  EXPECT_EQ(sw.points[3].scenario.model.channel.spec, "bernoulli(0.5)");
  EXPECT_EQ(sw.points[3].scenario.model.comm.controller, "utility");
  // Common random numbers: every point shares the sweep's seeds.
  const auto manifest = sweep_manifest(sw);
  EXPECT_EQ(manifest[0].seed, manifest[sw.runs].seed);
  EXPECT_NE(manifest[0].seed, manifest[1].seed);
  EXPECT_NE(manifest[0].fingerprint, manifest[sw.runs].fingerprint);
}

TEST_F(SweepFiles, LockstepZipsEqualLists) {
  const Sweep sw = load_sweep(write("[sweep]\nmode = lockstep\ncomm.beta_send = 0.3, 0.9\n"
                                    "comm.beta_receive = 0.6, 0.9\n"));
  ASSERT_EQ(sw.points.size(), 2u);
  EXPECT_DOUBLE_EQ(sw.points[0].scenario.model.comm.beta_receive, 0.6);
  EXPECT_DOUBLE_EQ(sw.points[1].scenario.model.comm.beta_send, 0.9);
  EXPECT_THAT(error_of("[sweep]\nmode = lockstep\ncomm.beta_send = 0.3, 0.9\ncomm.beta_receive = 0.6\n"),
              HasSubstr("equal length"));
}

TEST_F(SweepFiles, ChannelSpecsCanBeSweptWhole) {
  const Sweep sw = load_sweep(write("[sweep]\nchannel.spec = ideal, range(2) | gilbert(loss=0.3, burst=5)\n"));
  ASSERT_EQ(sw.points.size(), 2u);
  EXPECT_EQ(sw.points[1].scenario.model.channel.spec, "range(2) | gilbert(loss=0.3, burst=5)");
}

TEST_F(SweepFiles, ErrorsNameFileAndLineBeforeAnythingRuns) {
  EXPECT_THAT(error_of("[sweep]\ncomm.beta_sned = 0.1, 0.2\n"), HasSubstr("not a scenario key"));
  EXPECT_THAT(error_of("[sweep]\nloss = 1..0 step 0.1\n"), AllOf(HasSubstr("s.ini:5"), HasSubstr("empty range")));
  EXPECT_THAT(error_of("[sweep]\nloss = 0..1 step 0\n"), HasSubstr("step"));
  EXPECT_THAT(error_of("[sweep]\nloss = 0, 1\n"), HasSubstr("never used"));
  EXPECT_THAT(error_of("[channel]\nspec = bernoulli(${lost})\n[sweep]\nloss = 0, 1\n"), HasSubstr("${lost}"));
  EXPECT_THAT(error_of("[sweep]\ncomm.beta_send = 0.5, 1.5\n"), HasSubstr("out of range"));
  EXPECT_THAT(error_of("[channel]\nspec = bernoulli(${loss})\n[sweep]\nloss = 0, 2\n"), HasSubstr("channel.spec"));
  EXPECT_THAT(error_of("[sweep]\nmode = diagonal\ncomm.beta_send = 0.1\n"), HasSubstr("grid, lockstep"));
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int sh(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The same sweep run in process, and as two shards collated afterwards, gives
// byte-identical statistics; a missing run is reported, not averaged away.
TEST_F(SweepFiles, ShardsCollateToTheInProcessResult) {
  const std::string file = std::string(WAGGLE_SOURCE_DIR) + "/tests/cli/sweep_small.ini";
  const std::string w = std::string("'") + WAGGLE_BINARY + "' ";
  const std::string a = (dir_ / "a").string(), b = (dir_ / "b").string();
  ASSERT_EQ(sh(w + "sweep '" + file + "' --out '" + a + "' -q --jobs 2 >/dev/null 2>&1"), 0);
  ASSERT_EQ(sh(w + "sweep '" + file + "' --out '" + b + "' -q --shard 1/2 >/dev/null 2>&1"), 0);
  EXPECT_EQ(sh(w + "collate '" + b + "' >/dev/null 2>&1"), 1) << "half the runs are missing";
  ASSERT_EQ(sh(w + "sweep '" + file + "' --out '" + b + "' -q --shard 0/2 >/dev/null 2>&1"), 0);
  ASSERT_EQ(sh(w + "collate '" + b + "' >/dev/null 2>&1"), 0);
  EXPECT_EQ(slurp(dir_ / "a/summary.csv"), slurp(dir_ / "b/summary.csv"));
  EXPECT_FALSE(slurp(dir_ / "a/summary.csv").empty());
  // An interrupted run (no summary.json) is not complete.
  fs::remove(dir_ / "b/runs/p001_r002/summary.json");
  EXPECT_EQ(sh(w + "collate '" + b + "' 2>&1 | grep -q p001_r002"), 0);
  // Rerunning the sweep redoes only that run, and the result is unchanged.
  ASSERT_EQ(sh(w + "sweep '" + file + "' --out '" + b + "' -q >/dev/null 2>&1"), 0);
  EXPECT_EQ(slurp(dir_ / "a/summary.csv"), slurp(dir_ / "b/summary.csv"));
  // A different sweep refuses to reuse the folder.
  EXPECT_EQ(sh(w + "sweep '" + file + "' --out '" + b + "' --set run.ticks=300 -q >/dev/null 2>&1"), 2);
}

// --- Sweep folders: --force, the manifest written once, usage errors, plots. ---

std::string waggle_cmd() { return std::string("'") + WAGGLE_BINARY + "' "; }
std::string small_sweep() { return std::string(WAGGLE_SOURCE_DIR) + "/tests/cli/sweep_small.ini"; }

TEST_F(SweepFiles, SweepForceRefusesFolderWithoutMarker) {
  const fs::path out = dir_ / "mine";
  fs::create_directories(out);
  std::ofstream(out / "notes.txt") << "keep me";
  const std::string err = (dir_ / "err.txt").string();
  EXPECT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + out.string() + "' --force -q 2>'" + err + "'"),
            2);
  EXPECT_THAT(slurp(err), HasSubstr(".waggle-output"));
  EXPECT_THAT(slurp(err), HasSubstr(out.string()));
  EXPECT_EQ(slurp(out / "notes.txt"), "keep me");
}

TEST_F(SweepFiles, SweepForceFromAShardIsRefused) {
  const std::string a = (dir_ / "a").string();
  ASSERT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + a + "' --shard 0/2 -q"), 0);
  EXPECT_TRUE(fs::exists(dir_ / "a" / ".waggle-output"));
  const std::string manifest = slurp(dir_ / "a" / "manifest.csv");
  // Another sweep: a shard may not discard the folder other processes write into.
  EXPECT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + a +
               "' --set run.ticks=300 --force --shard 1/2 -q 2>/dev/null"),
            2);
  EXPECT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + a +
               "' --set run.ticks=300 --force --run p000_r000 -q 2>/dev/null"),
            2);
  EXPECT_EQ(slurp(dir_ / "a" / "manifest.csv"), manifest);
  EXPECT_TRUE(fs::exists(dir_ / "a" / "runs" / "p000_r000" / "summary.json"));
  // One process resets it (in place: the marker stays, the old runs go).
  ASSERT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + a + "' --set run.ticks=300 --force --plan -q" +
               " >/dev/null"),
            0);
  EXPECT_NE(slurp(dir_ / "a" / "manifest.csv"), manifest);
  EXPECT_TRUE(fs::exists(dir_ / "a" / ".waggle-output"));
  EXPECT_FALSE(fs::exists(dir_ / "a" / "runs"));
  EXPECT_TRUE(fs::exists(dir_ / "a" / "plan.txt"));
}

TEST_F(SweepFiles, SweepShardsDoNotRewriteManifest) {
  const std::string a = (dir_ / "a").string();
  ASSERT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + a + "' --plan -q >/dev/null"), 0);
  struct stat m0{}, p0{};
  ASSERT_EQ(::stat((dir_ / "a" / "manifest.csv").c_str(), &m0), 0);
  ASSERT_EQ(::stat((dir_ / "a" / "points.csv").c_str(), &p0), 0);
  ASSERT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + a + "' --shard 1/4 -q"), 0);
  ASSERT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + a + "' --run p001_r000 -q"), 0);
  struct stat m1{}, p1{};
  ASSERT_EQ(::stat((dir_ / "a" / "manifest.csv").c_str(), &m1), 0);
  ASSERT_EQ(::stat((dir_ / "a" / "points.csv").c_str(), &p1), 0);
  EXPECT_EQ(m0.st_ino, m1.st_ino) << "manifest.csv was written again by a shard or plan line";
  EXPECT_EQ(p0.st_ino, p1.st_ino) << "points.csv was written again by a shard or plan line";
  EXPECT_TRUE(fs::exists(dir_ / "a" / "runs" / "p001_r000" / "timing.json"));
}

TEST_F(SweepFiles, CollateMissingFolderExitsTwo) {
  const std::string err = (dir_ / "err.txt").string();
  EXPECT_EQ(sh(waggle_cmd() + "collate '" + (dir_ / "nothere").string() + "' 2>'" + err + "'"), 2);
  EXPECT_THAT(slurp(err), HasSubstr("nothere"));
  fs::create_directories(dir_ / "plain");
  EXPECT_EQ(sh(waggle_cmd() + "collate '" + (dir_ / "plain").string() + "' 2>'" + err + "'"), 2);
  EXPECT_THAT(slurp(err), HasSubstr("not a sweep folder"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "plain"), fs::directory_iterator()), 0);
}

TEST_F(SweepFiles, DamagedNumbersAreNeverReadAsZeros) {
  const std::string out = (dir_ / "s").string(), err = (dir_ / "err.txt").string();
  ASSERT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + out + "' -q >/dev/null 2>&1"), 0);
  const std::string summary = slurp(fs::path(out) / "summary.csv");
  // A run's summary whose block count does not parse is incomplete, not zero.
  const fs::path run = fs::path(out) / "runs" / "p000_r000" / "summary.json";
  std::string text = slurp(run);
  const auto at = text.find("\"blocks\": ");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 10, "x");
  { std::ofstream(run) << text; }
  EXPECT_EQ(sh(waggle_cmd() + "collate '" + out + "' >/dev/null 2>'" + err + "'"), 1);
  EXPECT_THAT(slurp(err), HasSubstr("p000_r000"));
  // A manifest whose run index does not parse names its file and line.
  ASSERT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + out + "' -q >/dev/null 2>&1"), 0);
  EXPECT_EQ(slurp(fs::path(out) / "summary.csv"), summary);
  std::string manifest = slurp(fs::path(out) / "manifest.csv");
  const auto line2 = manifest.find('\n') + 1;
  const auto third = manifest.find(',', manifest.find(',', line2) + 1) + 1;
  manifest.replace(third, manifest.find(',', third) - third, "1O");
  { std::ofstream(fs::path(out) / "manifest.csv") << manifest; }
  EXPECT_EQ(sh(waggle_cmd() + "collate '" + out + "' >/dev/null 2>'" + err + "'"), 2);
  EXPECT_THAT(slurp(err), HasSubstr("manifest.csv line 2: '1O' is not an integer"));
}

TEST_F(SweepFiles, SweepUnknownPlotVariableRefusedBeforeRunning) {
  const std::string a = (dir_ / "a").string(), err = (dir_ / "err.txt").string();
  EXPECT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + a + "' --plot nonexistent -q 2>'" + err + "'"),
            2);
  EXPECT_THAT(slurp(err), HasSubstr("nonexistent"));
  EXPECT_FALSE(fs::exists(dir_ / "a")) << "nothing may be written or run";
  // collate too refuses it before writing anything.
  ASSERT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + a + "' -q >/dev/null"), 0);
  fs::remove(dir_ / "a" / "summary.csv");
  EXPECT_EQ(sh(waggle_cmd() + "collate '" + a + "' --plot nonexistent >/dev/null 2>&1"), 2);
  EXPECT_FALSE(fs::exists(dir_ / "a" / "summary.csv"));
}

// gnuplot draws to a temporary name: a gnuplot that fails (here, after
// drawing) leaves no figure under the final name and no temporary file.
TEST_F(SweepFiles, FailedGnuplotLeavesNoFigure) {
  if (sh("command -v gnuplot >/dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  const std::string a = (dir_ / "a").string();
  ASSERT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + a + "' -q >/dev/null"), 0);
  fs::create_directories(dir_ / "bin");
  std::ofstream(dir_ / "bin" / "gnuplot") << "#!/bin/sh\n" << "\"$REAL_GNUPLOT\" \"$@\"\nexit 1\n";
  fs::permissions(dir_ / "bin" / "gnuplot", fs::perms::owner_all);
  const std::string env = "REAL_GNUPLOT=\"$(command -v gnuplot)\" PATH='" + (dir_ / "bin").string() + "':\"$PATH\" ";
  EXPECT_EQ(sh(env + waggle_cmd() + "collate '" + a + "' --plot loss >/dev/null 2>&1"), 0) << "a plot is a warning";
  for (const auto& e : fs::directory_iterator(dir_ / "a")) {
    const std::string n = e.path().filename().string();
    EXPECT_NE(n, "summary.png");
    EXPECT_NE(n, "summary.svg");
    EXPECT_EQ(n.find(".tmp."), std::string::npos) << n;
  }
  // With a working gnuplot the figures appear, and the scripts still draw by hand.
  ASSERT_EQ(sh(waggle_cmd() + "collate '" + a + "' --plot loss >/dev/null 2>&1"), 0);
  EXPECT_GT(fs::file_size(dir_ / "a" / "summary.png"), 1000u);
  fs::remove(dir_ / "a" / "summary.svg");
  ASSERT_EQ(sh("cd '" + a + "' && gnuplot summary_svg.gp >/dev/null 2>&1"), 0);
  EXPECT_TRUE(fs::exists(dir_ / "a" / "summary.svg"));
}

// A variable whose values are not numbers (a controller, a channel spec) is
// plotted as bars with their intervals, one per value and group, labelled
// with the value; a numeric one stays a line against its values.
TEST_F(SweepFiles, ACategoricalVariableIsPlottedAsLabelledBars) {
  const std::string a = (dir_ / "a").string();
  ASSERT_EQ(sh(waggle_cmd() + "sweep '" + small_sweep() + "' --out '" + a + "' --plot comm.controller -q >/dev/null"),
            0);
  const std::string dat = slurp(dir_ / "a" / "plot.dat"), gp = slurp(dir_ / "a" / "summary_png.gp");
  EXPECT_THAT(dat, HasSubstr("# loss=0\n0\tutility\t"));
  EXPECT_THAT(dat, HasSubstr("\n1\trcs\t"));
  EXPECT_THAT(dat, HasSubstr("# loss=0.5\n0\tutility\t"));
  EXPECT_THAT(gp, HasSubstr("with boxerrorbars"));
  EXPECT_THAT(gp, HasSubstr(":xtic(2)"));
  EXPECT_THAT(gp, HasSubstr("title 'loss=0.5'"));
  if (sh("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_GT(fs::file_size(dir_ / "a" / "summary.png"), 1000u);
  }
  ASSERT_EQ(sh(waggle_cmd() + "collate '" + a + "' --plot loss >/dev/null 2>&1"), 0);
  EXPECT_THAT(slurp(dir_ / "a" / "summary_png.gp"), Not(HasSubstr("boxerrorbars")));
  EXPECT_THAT(slurp(dir_ / "a" / "plot.dat"), HasSubstr("# comm.controller=utility\n0\t"));
}

// A channel spec holds '|', which would end a Markdown table cell even in a
// code span: summary.md escapes it, and the table keeps its columns.
TEST_F(SweepFiles, AChannelSpecInTheSummaryTableKeepsItsCell) {
  const fs::path file = dir_ / "specs.ini";
  std::ofstream(file) << "[scenario]\nbase = " << WAGGLE_SOURCE_DIR << "/scenarios/base.ini\nname = specs\n"
                      << "[robots]\ncount = 16\n[arena]\nblocks = 20\n[run]\nticks = 100\nruns = 1\n"
                      << "[sweep]\nchannel.spec = ideal, range(2) | bernoulli(0.5)\n";
  const std::string a = (dir_ / "a").string();
  ASSERT_EQ(sh(waggle_cmd() + "sweep '" + file.string() + "' --out '" + a + "' -q >/dev/null"), 0);
  const std::string md = slurp(dir_ / "a" / "summary.md");
  EXPECT_THAT(md, HasSubstr("| `range(2) \\| bernoulli(0.5)` |"));
  // Every row has as many cells as the header: unescaped '|' are the separators.
  std::istringstream in(md);
  std::string line;
  std::vector<long> separators;
  while (std::getline(in, line)) {
    if (line.rfind("|", 0) != 0) continue;
    long n = 0;
    for (std::size_t k = 0; k < line.size(); ++k) n += line[k] == '|' && (k == 0 || line[k - 1] != '\\');
    separators.push_back(n);
  }
  ASSERT_EQ(separators.size(), 4u);  // header, rule, two points
  for (const long n : separators) EXPECT_EQ(n, separators[0]);
}

}  // namespace
}  // namespace waggle::experiment
