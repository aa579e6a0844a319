// End-to-end: the `waggle` binary's exit codes, messages and outputs.

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

struct Result {
  int code = -1;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("waggle_cli_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs waggle with `args` (shell words) from the source tree.
  Result waggle(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = "cd '" + std::string(WAGGLE_SOURCE_DIR) + "' && '" + WAGGLE_BINARY + "' " + args +
                            " >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  // Shell-quoted path. (Appended piecewise: g++ 12 warns falsely on "'" + s + "'".)
  static std::string q(const fs::path& p) {
    std::string s(1, '\'');
    s.append(p.string());
    s.push_back('\'');
    return s;
  }

  fs::path dir_;
};

// A scenario small enough to run in a second: few robots, few ticks.
const char* kSmall =
    "[scenario]\nbase = %BASE%\nname = small\n"
    "[robots]\ncount = 16\n[arena]\nblocks = 20\n"
    "[run]\nticks = 600\nsample_every = 100\nruns = 4\n";

std::string small_scenario(const std::string& base) {
  std::string s = kSmall;
  s.replace(s.find("%BASE%"), 6, base);
  return s;
}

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
                            "\"events_per_second\"", "\"comm.beta_send\""}) {
    EXPECT_THAT(summary, HasSubstr(field));
  }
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

TEST_F(Cli, ExistingOutputIsKeptWithoutForce) {
  const std::string sc = write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  const fs::path out = dir_ / "o";
  fs::create_directories(out);
  std::ofstream(out / "precious.txt") << "keep me";
  Result r = waggle("run " + q(sc) + " --runs 1 --quiet --out " + q(out));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--force"));
  EXPECT_EQ(slurp(out / "precious.txt"), "keep me");
  r = waggle("run " + q(sc) + " --runs 1 --quiet --force --out " + q(out));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "precious.txt"));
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

TEST_F(Cli, PaperReportRegeneratesIdenticallyFromItsFiles) {
  const fs::path out = dir_ / "paper";
  const Result r = waggle("paper --suite tests/cli/small_suite.ini --runs 3 --ticks 300 --set robots.count=16 "
                          "--quiet --out " + q(out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("| set9 |"));
  EXPECT_THAT(r.out, HasSubstr("995.22")) << "the paper's value beside ours";
  for (const char* f : {"report.md", "table3.csv", "conditions.csv", "runs.csv", "blocks_over_time.csv"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const std::string report = slurp(out / "report.md"), table = slurp(out / "table3.csv");
  fs::remove(out / "table3.csv");
  fs::remove(out / "conditions.csv");
  const Result again = waggle("paper --report-only --quiet --out " + q(out));
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(slurp(out / "report.md"), report) << "the report keeps the command that made the runs";
  EXPECT_EQ(slurp(out / "table3.csv"), table);
  EXPECT_TRUE(fs::exists(out / "conditions.csv"));
  EXPECT_EQ(waggle("paper --report-only --out " + q(dir_ / "nothing")).code, 2);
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
  r = waggle("channel --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("collide stage is not applied"));
  EXPECT_THAT(r.out, HasSubstr("1 to 100000000"));
}

}  // namespace
