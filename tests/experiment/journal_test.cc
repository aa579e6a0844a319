#include "experiment/journal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <unistd.h>

#include "experiment/runner.h"

namespace waggle::experiment {
namespace {

namespace fs = std::filesystem;

// A real run with a lossy channel, so every counter and the per-stage list
// carry values, and a performance that is not a round number.
RunResult lossy_run() {
  ModelConfig m;
  m.run.ticks = 2500;
  m.run.seed = 11;
  m.robots.count = 24;
  m.arena.blocks = 30;
  m.channel.spec = "range(3) | bernoulli(0.2) | delay(const, 250ms)";
  return run_once(m);
}

void expect_identical(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.blocks, b.blocks);
  EXPECT_EQ(a.inaccuracies, b.inaccuracies);
  if (std::isnan(a.performance)) EXPECT_TRUE(std::isnan(b.performance));
  else EXPECT_EQ(a.performance, b.performance);  // bit for bit, not near
  EXPECT_EQ(a.wall_seconds, b.wall_seconds);
  EXPECT_EQ(a.events_executed, b.events_executed);
  EXPECT_EQ(a.robot_ticks, b.robot_ticks);
  EXPECT_EQ(a.hash, b.hash);
  EXPECT_EQ(a.comm, b.comm);
  EXPECT_EQ(a.medium.delivered, b.medium.delivered);
  EXPECT_EQ(a.medium.lost, b.medium.lost);
  EXPECT_EQ(a.medium.offered, b.medium.offered);
  EXPECT_EQ(a.medium.in_flight, b.medium.in_flight);
  EXPECT_EQ(a.medium.lost_by_stage, b.medium.lost_by_stage);
  ASSERT_EQ(a.series.size(), b.series.size());
  for (std::size_t k = 0; k < a.series.size(); ++k) {
    EXPECT_EQ(a.series[k].tick, b.series[k].tick);
    EXPECT_EQ(a.series[k].cum_blocks, b.series[k].cum_blocks);
    EXPECT_EQ(a.series[k].int_inaccuracies, b.series[k].int_inaccuracies);
    EXPECT_EQ(a.series[k].lost_or_collided, b.series[k].lost_or_collided);
    EXPECT_EQ(a.series[k].rejected_min_tau, b.series[k].rejected_min_tau);
  }
}

TEST(Journal, RecordRoundTripsBitForBit) {
  const RunResult r = lossy_run();
  ASSERT_GT(r.medium.lost, 0u);
  ASSERT_FALSE(r.medium.lost_by_stage.empty());
  const std::string text = encode_run(r, "abc123");
  const auto back = decode_run(text, "abc123");
  ASSERT_TRUE(back.has_value()) << text.substr(0, 400);
  expect_identical(r, *back);
  EXPECT_EQ(encode_run(*back, "abc123"), text);
}

TEST(Journal, NanPerformanceAndOddDoublesRoundTrip) {
  RunResult r;
  r.performance = std::numeric_limits<double>::quiet_NaN();
  r.wall_seconds = 0.1 + 0.2;  // not a short decimal
  const auto back = decode_run(encode_run(r, "f"), "f");
  ASSERT_TRUE(back.has_value());
  EXPECT_TRUE(std::isnan(back->performance));
  EXPECT_EQ(back->wall_seconds, 0.1 + 0.2);
}

TEST(Journal, AnotherFingerprintIsNotUsed) {
  const std::string text = encode_run(lossy_run(), "aaaa");
  EXPECT_FALSE(decode_run(text, "aaab").has_value());
  EXPECT_FALSE(decode_run(text, "aaa").has_value());
}

TEST(Journal, TruncatedOrDamagedRecordIsNotUsed) {
  const std::string text = encode_run(lossy_run(), "fp");
  // Every proper prefix: a record cut anywhere is refused, never half-read.
  for (std::size_t n = 0; n < text.size(); n += 7) {
    EXPECT_FALSE(decode_run(text.substr(0, n), "fp").has_value()) << "prefix of " << n << " bytes";
  }
  EXPECT_FALSE(decode_run(text.substr(0, text.size() - 1), "fp").has_value());
  EXPECT_FALSE(decode_run(text + "x\n", "fp").has_value()) << "bytes after the end";
  std::string bad = text;
  bad.replace(bad.find("result ") + 7, 1, "x");
  EXPECT_FALSE(decode_run(bad, "fp").has_value()) << "a number that is not one";
  std::string version = text;
  version.replace(0, std::string("waggle-run 2").size(), "waggle-run 3");
  EXPECT_FALSE(decode_run(version, "fp").has_value()) << "another format version";
}

TEST(Journal, SavesAndLoadsByConditionAndIndex) {
  const fs::path dir = fs::temp_directory_path() / ("waggle_journal_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const RunResult r = lossy_run();
  {
    const RunJournal j(dir / "runs");
    j.save("set9", 3, "fp1", r);
    const auto back = j.load("set9", 3, "fp1");
    ASSERT_TRUE(back.has_value());
    expect_identical(r, *back);
    EXPECT_FALSE(j.load("set9", 4, "fp1").has_value());
    EXPECT_FALSE(j.load("rcs", 3, "fp1").has_value());
    EXPECT_FALSE(j.load("set9", 3, "fp2").has_value());
  }
  for (const auto& e : fs::directory_iterator(dir / "runs")) {
    EXPECT_EQ(e.path().filename().string(), "set9.r3.run") << "no temporary file left";
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace waggle::experiment
