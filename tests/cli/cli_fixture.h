#pragma once
// The fixture of the end-to-end tests: runs the real `waggle` binary in a
// scratch folder and captures its exit code, stdout and stderr.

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

namespace waggle_cli_test {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

struct Result {
  int code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const fs::path& p) {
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
  Result waggle(const std::string& args) { return waggle_env("", args); }
  // The same with `env` (shell assignments, "A=1 B=2 ") in front.
  Result waggle_env(const std::string& env, const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = "cd '" + std::string(WAGGLE_SOURCE_DIR) + "' && " + env + "'" + WAGGLE_BINARY + "' " +
                            args + " >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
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
inline const char* kSmall =
    "[scenario]\nbase = %BASE%\nname = small\n"
    "[robots]\ncount = 16\n[arena]\nblocks = 20\n"
    "[run]\nticks = 600\nsample_every = 100\nruns = 4\n";

inline std::string small_scenario(const std::string& base) {
  std::string s = kSmall;
  s.replace(s.find("%BASE%"), 6, base);
  return s;
}

}  // namespace waggle_cli_test
