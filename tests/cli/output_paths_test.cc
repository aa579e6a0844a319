// What waggle may write, end to end (experiment/output.h): single files never
// replace an input or a file waggle did not write, --force keeps what waggle
// did not write, a sweep's --force replaces the old folder whole or not at all,
// and one folder has one writer at a time. Each test is named after what it
// guards against.

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_fixture.h"

namespace {

using namespace waggle_cli_test;

class OutputPaths : public Cli {
 protected:
  std::string scenario() {
    return write("small.ini", small_scenario(std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini"));
  }
  // A recording of a short run, and its path.
  fs::path recording() {
    const Result r = waggle("run " + q(scenario()) + " --runs 1 --ticks 50 --record rec.wgr --quiet --out " +
                            q(dir_ / "rec"));
    EXPECT_EQ(r.code, 0) << r.err;
    return dir_ / "rec" / "small" / "run_000" / "rec.wgr";
  }
  // Starts `waggle ARGS` in the background (its pid is waggle's own: exec).
  pid_t spawn(const std::string& args) {
    const std::string cmd = "cd '" + std::string(WAGGLE_SOURCE_DIR) + "' && exec '" + WAGGLE_BINARY + "' " + args +
                            " >/dev/null 2>&1 </dev/null";
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid;
  }
  // The staging folders beside dir_/NAME (".NAME.waggle-staging.*").
  std::vector<fs::path> staging(const std::string& name) {
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(dir_)) {
      if (e.path().filename().string().rfind("." + name + ".waggle-staging.", 0) == 0) found.push_back(e.path());
    }
    return found;
  }
  // Waits (up to 20 s) until `ready` holds.
  template <class F>
  static bool wait_for(F ready) {
    for (int k = 0; k < 800; ++k) {
      if (ready()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
    return ready();
  }
};

TEST_F(OutputPaths, ViewExportNeverOverwritesItsInputOrAFileWaggleDidNotWrite) {
  const fs::path rec = recording();
  const std::string before = slurp(rec);
  Result r = waggle("view " + q(rec) + " --export " + q(rec));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("an input of this command"));
  r = waggle("view " + q(rec) + " --export " + q(rec) + " --force");
  EXPECT_EQ(r.code, 2) << "not even with --force";
  EXPECT_EQ(slurp(rec), before);
  // Someone else's file: refused without --force.
  const std::string readme = write("README.md", "# mine\n");
  r = waggle("view " + q(rec) + " --export " + q(readme));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("waggle did not write it"));
  EXPECT_EQ(slurp(readme), "# mine\n");
  // A page waggle exported is replaced; a folder is refused.
  const fs::path page = dir_ / "page.html";
  EXPECT_EQ(waggle("view " + q(rec) + " --export " + q(page)).code, 0);
  EXPECT_EQ(waggle("view " + q(rec) + " --export " + q(page)).code, 0);
  r = waggle("view " + q(rec) + " --export " + q(dir_));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("is a folder"));
  // A folder given as the recording is a clear error, not a stream error.
  r = waggle("view " + q(dir_));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("is a folder"));
}

// `view --frame` takes a tick >= 0; a negative one is an error, not the
// first frame.
TEST_F(OutputPaths, ViewFrameRefusesANegativeTick) {
  const fs::path rec = recording();
  Result r = waggle("view " + q(rec) + " --frame -5");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--frame must be a tick >= 0, got -5"));
  EXPECT_EQ(r.out, "");
  r = waggle("view " + q(rec) + " --frame 0");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\"tick\":0"));
}

// view --frame T --png FILE draws that frame as a PNG; like --export it never
// replaces the recording or a file waggle did not write, and a picture it
// drew is replaced.
TEST_F(OutputPaths, ViewPngDrawsAFrameAndNeverOverwritesWhatItDidNotWrite) {
  const fs::path rec = recording();
  const fs::path png = dir_ / "frame.png";
  Result r = waggle("view " + q(rec) + " --frame 0 --png " + q(png) + " --width 300");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote"));
  const std::string bytes = slurp(png.string());
  ASSERT_GT(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(static_cast<unsigned char>(bytes[18]) * 256 + static_cast<unsigned char>(bytes[19]), 300);
  r = waggle("view " + q(rec) + " --frame 0 --png " + q(png));  // its own picture: replaced
  EXPECT_EQ(r.code, 0) << r.err;
  const std::string before = slurp(rec.string());
  r = waggle("view " + q(rec) + " --frame 0 --png " + q(rec) + " --force");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(slurp(rec.string()), before);
  const fs::path notes = dir_ / "notes.txt";
  std::ofstream(notes) << "mine\n";
  r = waggle("view " + q(rec) + " --frame 0 --png " + q(notes));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("waggle did not write it"));
  EXPECT_EQ(slurp(notes.string()), "mine\n");
  r = waggle("view " + q(rec) + " --png " + q(png));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--png draws one frame: give --frame T"));
  r = waggle("view " + q(rec) + " --frame 0 --png " + q(png) + " --width 4");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--width must be in 16..8192"));
}

TEST_F(OutputPaths, EmulateOutputsNeverOverwriteItsInputsAndAreCheckedBeforeItRuns) {
  const std::string sc = scenario();
  const std::string before = slurp(sc);
  const std::string base = std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini";
  const std::string base_before = slurp(base);
  for (const char* option : {"--stats", "--pcap", "--trace"}) {
    Result r = waggle("emulate " + q(sc) + " --ticks 20 --speed 50 -q " + option + " " + q(sc) + " --force");
    EXPECT_EQ(r.code, 2) << option;
    EXPECT_THAT(r.err, HasSubstr("an input of this command")) << option;
    r = waggle("emulate " + q(sc) + " --ticks 20 --speed 50 -q " + option + " " + q(base) + " --force");
    EXPECT_EQ(r.code, 2) << option << " onto the scenario's base";
  }
  EXPECT_EQ(slurp(sc), before);
  EXPECT_EQ(slurp(base), base_before);
  // A folder, or one name for two outputs, fails before anything runs.
  Result r = waggle("emulate " + q(sc) + " --ticks 20 --speed 50 -q --stats " + q(dir_));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("is a folder"));
  r = waggle("emulate " + q(sc) + " --ticks 20 --speed 50 -q --pcap " + q(dir_ / "x") + " --trace " + q(dir_ / "x"));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("name the same file"));
  EXPECT_FALSE(fs::exists(dir_ / "x"));
  EXPECT_FALSE(fs::exists(dir_ / "x.partial"));
  // An existing file of the user's needs --force.
  const std::string mine = write("mine.json", "{}\n");
  r = waggle("emulate " + q(sc) + " --ticks 20 --speed 50 -q --stats " + q(mine));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(slurp(mine), "{}\n");
}

TEST_F(OutputPaths, ForceKeepsTheUsersFilesInsideAFolderWaggleMade) {
  const std::string sc = scenario();
  const fs::path out = dir_ / "R";
  ASSERT_EQ(waggle("run " + q(sc) + " --runs 1 --ticks 100 --quiet --out " + q(out)).code, 0);
  std::ofstream(out / "notes.txt") << "notes";
  fs::create_directories(out / "myplots");
  Result r = waggle("run " + q(sc) + " --runs 1 --ticks 100 --quiet --force --out " + q(out));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("notes.txt"));
  EXPECT_THAT(r.err, HasSubstr("myplots/"));
  EXPECT_EQ(slurp(out / "notes.txt"), "notes");
  EXPECT_TRUE(fs::is_directory(out / "myplots"));
  // Moved out, --force replaces what waggle wrote.
  fs::remove(out / "notes.txt");
  fs::remove(out / "myplots");
  r = waggle("run " + q(sc) + " --runs 1 --ticks 100 --quiet --force --out " + q(out));
  EXPECT_EQ(r.code, 0) << r.err;

  // The same for a sweep.
  const fs::path sw = dir_ / "S";
  const std::string sweep = std::string(WAGGLE_SOURCE_DIR) + "/tests/cli/sweep_small.ini";
  ASSERT_EQ(waggle("sweep " + q(sweep) + " --quiet --out " + q(sw)).code, 0);
  std::ofstream(sw / "notes.txt") << "notes";
  r = waggle("sweep " + q(sweep) + " --set run.ticks=300 --quiet --force --out " + q(sw));
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("notes.txt"));
  EXPECT_EQ(slurp(sw / "notes.txt"), "notes");
}

TEST_F(OutputPaths, SweepForceReplacesTheOldFolderWholeOrNotAtAll) {
  const fs::path sw = dir_ / "S";
  const std::string sweep = std::string(WAGGLE_SOURCE_DIR) + "/tests/cli/sweep_small.ini";
  ASSERT_EQ(waggle("sweep " + q(sweep) + " --quiet --out " + q(sw)).code, 0);
  const std::string summary = slurp(sw / "summary.csv");
  const std::string manifest = slurp(sw / "manifest.csv");
  // Another sweep into it, interrupted: the old folder is as it was, and no
  // staging folder is left.
  const pid_t pid = spawn("sweep " + q(sweep) + " --set run.ticks=200000 --quiet --force --out " + q(sw));
  ASSERT_GE(pid, 0);
  EXPECT_TRUE(wait_for([&] { return !staging("S").empty(); })) << "the new sweep runs beside the old folder";
  // Interrupted, best once a run has finished (its interrupt handler is set
  // by then; a slow build may not get that far, see below).
  wait_for([&] {
    for (const fs::path& p : staging("S")) {
      if (fs::exists(p / "runs")) return true;
    }
    return false;
  });
  EXPECT_EQ(slurp(sw / "summary.csv"), summary) << "while it runs, the old results stay";
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_EQ(slurp(sw / "summary.csv"), summary);
  EXPECT_EQ(slurp(sw / "manifest.csv"), manifest);
  // Interrupted after its handler was set (exit 130), it removed its staging
  // folder; a signal before that ended it like kill -9, and the next --force
  // removes what it left (AStagingFolderLeftByAKilledProcessIsRemovedNextTime).
  if (WIFEXITED(status) && WEXITSTATUS(status) == 130) {
    EXPECT_TRUE(staging("S").empty());
  }
  // Run to the end, it replaces the folder whole and leaves no staging folder.
  const Result r = waggle("sweep " + q(sweep) + " --set run.ticks=300 --quiet --force --out " + q(sw));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(sw / "manifest.csv"), manifest);
  EXPECT_TRUE(staging("S").empty());
}

TEST_F(OutputPaths, AStagingFolderLeftByAKilledProcessIsRemovedNextTime) {
  const std::string sc = scenario();
  const fs::path out = dir_ / "R";
  ASSERT_EQ(waggle("run " + q(sc) + " --runs 1 --ticks 100 --quiet --out " + q(out)).code, 0);
  const pid_t pid = spawn("run " + q(sc) + " --runs 2 --ticks 200000 --quiet --force --out " + q(out));
  ASSERT_GE(pid, 0);
  wait_for([&] { return !staging("R").empty(); });
  ASSERT_EQ(staging("R").size(), 1u);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_EQ(staging("R").size(), 1u) << "kill -9 leaves it";
  const Result r = waggle("run " + q(sc) + " --runs 1 --ticks 100 --quiet --force --out " + q(out));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(staging("R").empty()) << "the next --force removes it";
}

TEST_F(OutputPaths, TwoForceRunsOnOneFolderAtOnceAreRefusedOneAtATime) {
  const std::string sc = scenario();
  const fs::path out = dir_ / "R";
  ASSERT_EQ(waggle("run " + q(sc) + " --runs 1 --ticks 100 --quiet --out " + q(out)).code, 0);
  const pid_t pid = spawn("run " + q(sc) + " --runs 2 --ticks 200000 --quiet --force --out " + q(out));
  ASSERT_GE(pid, 0);
  ASSERT_TRUE(wait_for([&] { return !staging("R").empty(); }));
  const Result second = waggle("run " + q(sc) + " --runs 1 --ticks 100 --quiet --force --out " + q(out));
  EXPECT_EQ(second.code, 2);
  EXPECT_THAT(second.err, HasSubstr("being written by another waggle command"));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  // The lock went with the first process: the folder can be written again.
  const Result third = waggle("run " + q(sc) + " --runs 1 --ticks 100 --quiet --force --out " + q(out));
  EXPECT_EQ(third.code, 0) << third.err;
}

}  // namespace
