// The controller registry and the hooks a controller gets (robots/controller.h).

#include "robots/controller.h"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

#include "robots/comm_policy.h"

namespace waggle::robots {
namespace {

const world::GridGeometry kGrid(24.0, 12.0, 0.2);

TEST(ControllerRegistry, ListsThePapersControllersOnceEach) {
  std::set<std::string> names;
  for (const ControllerEntry* e : controller_registry()) {
    SCOPED_TRACE(std::string(e->name));
    EXPECT_TRUE(names.insert(std::string(e->name)).second) << "registered twice";
    EXPECT_FALSE(e->synopsis.empty());
    EXPECT_EQ(find_controller(e->name), e);
    EXPECT_EQ(&controller_named(e->name), &e->instance());
    // talks() needs a belief grid to describe.
    EXPECT_TRUE(e->instance().remembers() || !e->instance().talks());
  }
  for (const char* n : {"crw", "utility", "rcs", "silent", "fordyca"}) EXPECT_TRUE(names.count(n)) << n;
  EXPECT_EQ(controller_names(), "crw, utility, rcs, silent, fordyca");
  EXPECT_FALSE(controller_named("crw").remembers());
  EXPECT_TRUE(controller_named("silent").remembers());
  EXPECT_FALSE(controller_named("silent").talks());
  for (const char* n : {"utility", "rcs", "fordyca"}) EXPECT_TRUE(controller_named(n).talks()) << n;
}

TEST(ControllerRegistry, AnUnknownNameListsTheKnownOnes) {
  EXPECT_EQ(find_controller("Utility"), nullptr);
  try {
    controller_named("ants");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'ants'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("crw, utility, rcs, silent, fordyca"), std::string::npos) << e.what();
  }
}

// A controller outside the registry, as a user would write one: the policy
// sends what its select() picks and refuses what its admits() refuses, before
// the common accept rule.
class EvenRowsOnly final : public Controller {
 public:
  std::optional<int> select(const CommPolicy& policy, BeliefGrid&, core::Rng&) const override {
    return policy.grid().index(4, 6);
  }
  bool admits(const CommPolicy&, const Packet& p) const override { return p.y % 2 == 0; }
};

TEST(ControllerHooks, PolicyCallsSelectAndAdmits) {
  const EvenRowsOnly mine;
  const CommPolicy policy(CommParams{}, kGrid, mine);
  EXPECT_EQ(&policy.controller(), &mine);
  DecayTable decay{0.001, 1e-4};
  BeliefGrid belief{kGrid, decay, EmptyTau::kZero};
  core::Rng rng{3, "test.controller"};
  EXPECT_EQ(policy.select(belief, rng), kGrid.index(4, 6));

  Packet p;
  p.x = 5;
  p.y = 7;
  p.state = CellState::kEmpty;
  p.pheromone = 200;
  EXPECT_EQ(policy.accept(belief, p), Acceptance::kFiltered) << "odd row refused by admits()";
  p.y = 8;
  EXPECT_EQ(policy.accept(belief, p), Acceptance::kIntegrated);
  EXPECT_EQ(policy.accept(belief, p), Acceptance::kStale) << "then the common rule applies";

  // A step sends the selected cell as the robot believes it.
  CommParams always;
  always.beta_send = 1.0;
  always.beta_receive = 1.0;
  const CommPolicy sender(always, kGrid, mine);
  CommCounters counters;
  const std::optional<net::Frame> f = sender.step(belief, {}, rng, counters);
  ASSERT_TRUE(f.has_value());
  const DecodeResult d = decode(*f);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.packet().x, 4);
  EXPECT_EQ(d.packet().y, 6);
  EXPECT_EQ(d.packet().state, CellState::kUnknown);
}

// The base class talks and remembers but sends nothing.
TEST(ControllerHooks, DefaultsSendNothingAndAdmitEverything) {
  const Controller plain;
  EXPECT_TRUE(plain.remembers());
  EXPECT_TRUE(plain.talks());
  CommParams always;
  always.beta_send = 1.0;
  const CommPolicy policy(always, kGrid, plain);
  DecayTable decay{0.001, 1e-4};
  BeliefGrid belief{kGrid, decay, EmptyTau::kZero};
  core::Rng rng{3, "test.controller"};
  CommCounters counters;
  EXPECT_FALSE(policy.step(belief, {}, rng, counters).has_value());
  EXPECT_EQ(counters.nothing_to_send, 1u);
}

}  // namespace
}  // namespace waggle::robots
