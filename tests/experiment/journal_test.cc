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

using namespace scenario;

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
  version.replace(0, std::string("waggle-run 3").size(), "waggle-run 2");
  EXPECT_FALSE(decode_run(version, "fp").has_value()) << "another format version";
}

// Item 5 of the second round of lost-file defects: a journal entry edited,
// cut or of another format is damaged, with its line and why, never taken
// (B 27 -> 99 was published on resume) and never silently run again.
TEST(Journal, DamagedBookkeepingIsRefusedWithItsLineAndWhy) {
  const std::string text = encode_run(lossy_run(), "fp");
  EXPECT_EQ(inspect_run(text, "fp").kind, JournalEntry::Kind::kUsable);
  EXPECT_EQ(inspect_run(text, "other").kind, JournalEntry::Kind::kOtherRun);
  // An edited number, fingerprint or series row: the checksum no longer matches.
  for (const std::string& edit : {std::string("result "), std::string("fingerprint "), std::string("row ")}) {
    std::string bad = text;
    const auto at = bad.find(edit) + edit.size();
    bad[at] = bad[at] == '9' ? '8' : '9';
    const JournalEntry e = inspect_run(bad, "fp");
    EXPECT_EQ(e.kind, JournalEntry::Kind::kDamaged) << edit;
    EXPECT_NE(e.why.find("checksum mismatch"), std::string::npos) << e.why;
    EXPECT_GT(e.line, 3) << "the checksum's line";
  }
  // Cut anywhere, or with bytes appended: damaged, not another run's.
  for (std::size_t n = 0; n < text.size(); n += 11) {
    EXPECT_EQ(inspect_run(text.substr(0, n), "fp").kind, JournalEntry::Kind::kDamaged) << n;
  }
  EXPECT_EQ(inspect_run(text + "x\n", "fp").kind, JournalEntry::Kind::kDamaged);
  const JournalEntry old = inspect_run("waggle-run 2\nfingerprint fp\n", "fp");
  EXPECT_EQ(old.kind, JournalEntry::Kind::kDamaged);
  EXPECT_NE(old.why.find("format '2'"), std::string::npos) << old.why;
  EXPECT_EQ(inspect_run(std::string("\x7f""ELF\x02\x01", 6), "fp").why.find("not a waggle run record"), 0u);

  // RunJournal::load refuses the file by name and line.
  const fs::path dir = fs::temp_directory_path() / ("waggle_journal_damage_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const RunJournal j(dir);
  j.save("set9", 0, "fp", lossy_run());
  std::string edited = text;
  edited.replace(edited.find("result ") + 7, 1, "9");
  std::ofstream(dir / "set9.r0.run", std::ios::binary | std::ios::trunc) << edited;
  try {
    (void)j.load("set9", 0, "fp");
    ADD_FAILURE() << "an edited entry was used";
  } catch (const JournalDamage& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "set9.r0.run").string() + ":"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("checksum mismatch"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(j.load("set9", 1, "fp").has_value()) << "a missing entry is a run still to make";
  fs::remove_all(dir);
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
