#include "scenario/scenario.h"

#include "core/number.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <gmock/gmock.h>

namespace waggle::experiment {
namespace {

using namespace scenario;

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class ScenarioFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("waggle_scenario_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string error_of(const std::string& path) {
    try {
      Scenario s = load_scenario(path);
      finalize(s);
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST(Scenario, DefaultsAreTheModelReference) {
  const Scenario s;
  EXPECT_EQ(s.model.arena.blocks, 75);
  EXPECT_EQ(s.model.robots.count, 128);
  EXPECT_DOUBLE_EQ(s.model.memory.rho, 0.001);
  EXPECT_DOUBLE_EQ(s.model.channel.range_m, 2.0);
  EXPECT_EQ(s.model.run.ticks, 50'000);
  EXPECT_EQ(s.model.run.tick_ms, 200);
  EXPECT_EQ(s.runs, 50);
}

// Each number key's range is declared once, in the key table; the model's
// own checks (ModelConfig::validate, which calls each module's settings
// check, the one the constructors run) must refuse what the table refuses.
// Every ranged key is assigned, without the table's check, the first value
// outside each end of its range: the model must refuse it naming the key.
// The bounds themselves must pass both.
TEST(Keys, EveryRangeIsTheModels) {
  constexpr double kNoBound = 1e9;  // the table's "no upper bound"
  std::vector<std::string> wrong;
  int checked = 0;
  const auto model_error = [](const Scenario& s) -> std::string {
    try {
      s.model.validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  // The group a position key's rule names: arena.nest_center_x is in
  // "arena.nest", robots.start_x0 in "robots.start".
  const auto group_of = [](const std::string& key) { return key.substr(0, key.find('_')); };
  // The scenario's own settings, not the model's: how many runs, and what a
  // recording holds. No module reads them; the table is their only check.
  const std::set<std::string> scenario_only = {"run.runs", "output.record_every", "output.record_beliefs"};
  for (const KeySpec& k : key_table()) {
    if (!k.range || scenario_only.count(k.name)) continue;
    ASSERT_TRUE(k.assign) << k.name;
    const KeySpec::Range r = *k.range;
    std::vector<std::pair<double, bool>> probes;  // (value, refused)
    const double step_down = r.integer ? r.lo - 1 : std::nextafter(r.lo, -HUGE_VAL);
    if (r.lo > -kNoBound) probes.emplace_back(r.lo_open ? r.lo : step_down, true);
    if (r.lo > -kNoBound && !r.lo_open) probes.emplace_back(r.lo, false);
    if (r.hi < kNoBound) {
      if (!r.hi_open) probes.emplace_back(r.hi, false);
      probes.emplace_back(r.hi_open ? r.hi : r.integer ? r.hi + 1 : std::nextafter(r.hi, HUGE_VAL), true);
    }
    for (const auto& [value, refused] : probes) {
      Scenario s;
      k.assign(s, value);
      const std::string e = model_error(s);
      ++checked;
      if (refused && e.rfind(k.name + ":", 0) != 0 && e.rfind(group_of(k.name) + ":", 0) != 0)
        wrong.push_back(k.name + " = " + core::format_number(value) + " is outside the table's range but the model " +
                        (e.empty() ? "accepts it" : "says '" + e + "'"));
      // A bound may still be refused by a rule across keys (a nest at x = 0
      // sticks out of the arena; explore_speed above max_speed), but not by
      // a range of the key's own.
      if (!refused && e.rfind(k.name + ": must be", 0) == 0)
        wrong.push_back(k.name + " = " + core::format_number(value) + " is the table's bound but the model says '" + e +
                        "'");
    }
  }
  EXPECT_GT(checked, 60);
  EXPECT_THAT(wrong, ::testing::IsEmpty());
}

// The foot-bot keys name what they need: chipmunk a synchronous tick and the
// foot-bot's radius, fordyca avoidance chipmunk's bodies.
TEST(Keys, TheFootbotKeysRefuseWhatTheyCannotRun) {
  const auto error_of = [](const Scenario& s) -> std::string {
    try {
      s.model.validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  Scenario s;
  s.model.robots.footbot_avoidance = robots::FootbotAvoidance::kFordyca;
  EXPECT_THAT(error_of(s), HasSubstr("robots.footbot_avoidance: fordyca steers foot-bot bodies"));
  EXPECT_THAT(error_of(s), HasSubstr("robots.physics = chipmunk"));
  s.model.robots.physics = Physics::kChipmunk;
  s.model.robots.radius_m = 0.085036758;
  EXPECT_EQ(error_of(s), "");
  s.model.robots.radius_m = 0.1;
  EXPECT_THAT(error_of(s), HasSubstr("robots.physics: chipmunk simulates ARGoS's foot-bot"));
}

TEST(Scenario, BaseFileHoldsEveryKeyAtItsDefault) {
  const std::string base = std::string(WAGGLE_SOURCE_DIR) + "/scenarios/base.ini";
  Scenario s = load_scenario(base);
  const Scenario defaults;
  for (const KeySpec& k : key_table()) {
    if (k.name.rfind("scenario.", 0) == 0) continue;
    EXPECT_EQ(k.get(s), k.get(defaults)) << k.name;
  }
  // And every key appears in the file, so it documents them all.
  std::ifstream in(base);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const KeySpec& k : key_table()) {
    if (k.name.rfind("scenario.", 0) == 0) continue;
    const std::string key = k.name.substr(k.name.find('.') + 1);
    EXPECT_NE(text.find("\n" + key + " ="), std::string::npos) << k.name << " missing from base.ini";
  }
}

TEST(Scenario, PaperSuiteNamesTwelveConditionsWithThePapersBetas) {
  const std::string suite = std::string(WAGGLE_SOURCE_DIR) + "/scenarios/paper.ini";
  const auto members = suite_members(suite);
  ASSERT_EQ(members.size(), 12u);
  const double betas[9][2] = {{0.3, 0.3}, {0.3, 0.6}, {0.3, 0.9}, {0.6, 0.3}, {0.6, 0.6},
                              {0.6, 0.9}, {0.9, 0.3}, {0.9, 0.6}, {0.9, 0.9}};
  for (int k = 0; k < 9; ++k) {
    Scenario s = load_scenario(members[static_cast<std::size_t>(k)]);
    finalize(s);
    EXPECT_EQ(s.name, "set" + std::to_string(k + 1));
    EXPECT_EQ(s.model.comm.controller, "utility");
    EXPECT_DOUBLE_EQ(s.model.comm.beta_send, betas[k][0]) << s.name;
    EXPECT_DOUBLE_EQ(s.model.comm.beta_receive, betas[k][1]) << s.name;
    EXPECT_EQ(s.model.robots.count, 128);
  }
  Scenario rcs = load_scenario(members[9]);
  EXPECT_EQ(rcs.model.comm.controller, "rcs");
  EXPECT_DOUBLE_EQ(rcs.model.comm.beta_send, 0.9);
  EXPECT_EQ(load_scenario(members[10]).model.comm.controller, "crw");
  EXPECT_EQ(load_scenario(members[11]).model.comm.controller, "silent");
}

TEST_F(ScenarioFiles, FileOverridesBaseAndCommandLineOverridesFile) {
  write("b.ini", "[comm]\nbeta_send = 0.3\nbeta_receive = 0.4\n[robots]\ncount = 10\n");
  const std::string child = write("c.ini", "[scenario]\nbase = b.ini\nname = child\n[comm]\nbeta_send = 0.6\n");
  Scenario s = load_scenario(child);
  EXPECT_EQ(s.name, "child");
  EXPECT_DOUBLE_EQ(s.model.comm.beta_send, 0.6);
  EXPECT_DOUBLE_EQ(s.model.comm.beta_receive, 0.4);
  EXPECT_EQ(s.model.robots.count, 10);
  apply_overrides(s, {"comm.beta_send=0.9", "channel.spec=range(2) | bernoulli(0.5)"});
  EXPECT_DOUBLE_EQ(s.model.comm.beta_send, 0.9);
  EXPECT_EQ(s.model.channel.spec, "range(2) | bernoulli(0.5)");
  EXPECT_NO_THROW(finalize(s));
}

TEST_F(ScenarioFiles, NameDefaultsToTheFileStem) {
  EXPECT_EQ(load_scenario(write("my_condition.ini", "[comm]\nbeta_send = 0.5\n")).name, "my_condition");
}

TEST_F(ScenarioFiles, UnknownKeyNamesFileLineAndKey) {
  const std::string p = write("bad.ini", "# comment\n[comm]\nbeta_send = 0.3\nbeta_sned = 0.4\n");
  const std::string e = error_of(p);
  EXPECT_THAT(e, HasSubstr(p + ":4"));
  EXPECT_THAT(e, HasSubstr("unknown key 'comm.beta_sned'"));
}

TEST_F(ScenarioFiles, BadAndOutOfRangeValuesNameTheKeyAndLine) {
  EXPECT_THAT(error_of(write("a.ini", "[comm]\n\nbeta_send = 1.5\n")),
              AllOf(HasSubstr("a.ini:3"), HasSubstr("comm.beta_send"), HasSubstr("out of range")));
  EXPECT_THAT(error_of(write("b.ini", "[robots]\ncount = many\n")),
              AllOf(HasSubstr("b.ini:2"), HasSubstr("robots.count"), HasSubstr("'many'")));
  EXPECT_THAT(error_of(write("c.ini", "[comm]\ncontroller = telepathy\n")),
              AllOf(HasSubstr("comm.controller"), HasSubstr("utility")));
  EXPECT_THAT(error_of(write("d.ini", "[arena]\nblocks = 300\n")), HasSubstr("arena.blocks"));
  EXPECT_THAT(error_of(write("e.ini", "[run]\nticks = 10x\n")), HasSubstr("run.ticks"));
}

TEST_F(ScenarioFiles, CrossFieldErrorsAreCaughtByFinalize) {
  // 0.05 m cells make a 480 x 240 grid: packet coordinates are one byte.
  EXPECT_THAT(error_of(write("grid.ini", "[arena]\ncell = 0.05\n")), HasSubstr("256"));
  EXPECT_THAT(error_of(write("speed.ini", "[robots]\nexplore_speed = 0.5\n")), HasSubstr("robots.explore_speed"));
}

TEST_F(ScenarioFiles, BadChannelSpecIsRefusedBeforeAnyRun) {
  const std::string e = error_of(write("ch.ini", "[channel]\nspec = range(2) | bernuolli(0.1)\n"));
  EXPECT_THAT(e, HasSubstr("channel.spec"));
  EXPECT_THAT(e, HasSubstr("bernuolli"));
}

TEST_F(ScenarioFiles, MissingFileAndBaseCycleAreErrors) {
  EXPECT_THAT(error_of((dir_ / "nope.ini").string()), HasSubstr("no such scenario file"));
  write("x.ini", "[scenario]\nbase = y.ini\n");
  const std::string y = write("y.ini", "[scenario]\nbase = x.ini\n");
  EXPECT_THAT(error_of(y), HasSubstr("cycle"));
  EXPECT_THAT(error_of(write("z.ini", "[scenario]\nbase = missing.ini\n")), HasSubstr("no such file"));
}

TEST_F(ScenarioFiles, MalformedLineIsAnError) {
  EXPECT_THAT(error_of(write("m.ini", "[comm]\nbeta_send 0.3\n")), HasSubstr("m.ini:2"));
}

TEST(Scenario, OverrideWithoutEqualsIsAnError) {
  Scenario s;
  EXPECT_THROW(apply_overrides(s, {"comm.beta_send"}), ScenarioError);
  try {
    apply_overrides(s, {"comm.nope=1"});
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("--set comm.nope"));
  }
}

TEST(Scenario, IniTextRoundTrips) {
  Scenario s;
  apply_overrides(s, {"comm.beta_send=0.25", "robots.penalty=constant 7", "run.mode=async", "memory.rho=1e-05"});
  const std::string text = to_ini(s);
  const fs::path p = fs::temp_directory_path() / ("waggle_roundtrip_" + std::to_string(::getpid()) + ".ini");
  std::ofstream(p) << "[scenario]\nname = rt\n" << text.substr(text.find("[arena]"));
  Scenario back = load_scenario(p.string());
  fs::remove(p);
  for (const KeySpec& k : key_table()) {
    if (k.name.rfind("scenario.", 0) == 0) continue;
    EXPECT_EQ(k.get(back), k.get(s)) << k.name;
  }
}

// `[scenario] reading` (base.ini: text) sets defaults beneath the condition
// files; --reading (`chosen`) is laid over everything, as before.
TEST_F(ScenarioFiles, TheReadingAFileNamesSetsDefaultsBeneathTheFilesAboveIt) {
  fs::create_directories(dir_ / "readings");
  write("readings/r.ini", "[channel]\nocclusion = bodies\n[memory]\nrho = 0.002\n[comm:rcs]\nmin_tau = 0.3\n");
  write("base.ini", "[scenario]\nreading = r\n[memory]\nrho = 0.001\n[channel]\nocclusion = none\n");
  const std::string child = write("child.ini", "[scenario]\nbase = base.ini\n[memory]\nrho = 0.005\n");
  ReadingCache cache;
  auto read = [&](const std::string& path, const Reading* chosen, const std::vector<Override>& o) {
    Scenario s = load_scenario(path);
    apply_run_reading(s, chosen, o, cache);
    return s;
  };
  Scenario s = read(child, nullptr, {});
  EXPECT_EQ(s.reading, "r");
  EXPECT_EQ(s.model.channel.occlusion, Occlusion::kBodies);  // base.ini's value, replaced by its reading
  EXPECT_DOUBLE_EQ(s.model.memory.rho, 0.005);               // the condition's own value stays
  EXPECT_DOUBLE_EQ(s.model.comm.min_tau, Scenario().model.comm.min_tau);  // [comm:rcs] only
  EXPECT_THAT(s.origin.at("channel.occlusion").where, HasSubstr("r.ini:2"));
  EXPECT_TRUE(std::any_of(s.inputs.begin(), s.inputs.end(), [&](const std::string& in) {
    std::error_code ec;
    return fs::equivalent(in, dir_ / "readings/r.ini", ec);
  }));  // an input of the run, so no output may replace it
  // --set stays over it; a controller named on the command line picks the conditional section.
  s = read(child, nullptr, {"memory.rho=0.003", "comm.controller=rcs"});
  EXPECT_DOUBLE_EQ(s.model.memory.rho, 0.003);
  EXPECT_DOUBLE_EQ(s.model.comm.min_tau, 0.3);
  // The base file alone takes its reading over its own values.
  EXPECT_DOUBLE_EQ(read((dir_ / "base.ini").string(), nullptr, {}).model.memory.rho, 0.002);
  // A chosen reading overrides the condition too, and replaces the named one.
  const Reading chosen = load_reading(write("readings/c.ini", "[memory]\nrho = 0.004\n"));
  s = read(child, &chosen, {});
  EXPECT_EQ(s.reading, "c");
  EXPECT_DOUBLE_EQ(s.model.memory.rho, 0.004);
  EXPECT_EQ(s.model.channel.occlusion, Occlusion::kNone);
  // A condition naming spec runs the files' values as they stand.
  const std::string plain = write("plain.ini", "[scenario]\nbase = base.ini\nreading = spec\n");
  s = read(plain, nullptr, {});
  EXPECT_EQ(s.reading, "spec");
  EXPECT_EQ(s.model.channel.occlusion, Occlusion::kNone);
  EXPECT_DOUBLE_EQ(s.model.memory.rho, 0.001);
  // A name that resolves to nothing is refused with the line that gave it.
  const std::string bad = write("bad.ini", "[scenario]\nbase = base.ini\nreading = nosuch\n");
  try {
    read(bad, nullptr, {});
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("bad.ini:3: scenario.reading: --reading 'nosuch': no reading"));
  }
}

// One default for every command: each paper condition, loaded the way `waggle
// run` loads it, equals the same file under --reading text.
TEST(Scenario, EveryPaperConditionRunsUnderTextWithoutAReadingNamed) {
  const std::string dir = std::string(WAGGLE_SOURCE_DIR) + "/scenarios/";
  ReadingCache cache;
  const Reading text = load_reading(dir + "readings/text.ini");
  for (const std::string& m : suite_members(dir + "paper.ini")) {
    Scenario plain = load_scenario(m), chosen = load_scenario(m);
    apply_run_reading(plain, nullptr, {}, cache);
    apply_run_reading(chosen, &text, {}, cache);
    EXPECT_EQ(plain.reading, "text") << m;
    EXPECT_EQ(to_ini(plain, IniPurpose::kFingerprint), to_ini(chosen, IniPurpose::kFingerprint)) << m;
  }
}

}  // namespace
}  // namespace waggle::experiment
