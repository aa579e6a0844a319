// The scenario key table (every key, its default, unit, range and meaning) and
// apply_key, which sets one key from its text. About 400 lines: one entry per
// key, which is what keeps every key documented and checked in one place.

#include "core/number.h"
#include "core/text.h"
#include "scenario/scenario.h"
#include "scenario/scenario_keys.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <boost/program_options.hpp>

#include "core/time.h"
#include "net/channel.h"
#include "robots/controller.h"
#include "world/distribution.h"

namespace waggle::scenario {

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

double parse_double(const std::string& text) {
  const std::string t = core::trim(text);
  if (t.empty()) throw std::invalid_argument("expected a number, got an empty value");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE || !std::isfinite(v)) {
    throw std::invalid_argument("expected a number, got " + excerpt(t));
  }
  return v;
}

std::int64_t parse_int(const std::string& text) {
  const std::string t = core::trim(text);
  if (t.empty()) throw std::invalid_argument("expected an integer, got an empty value");
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(t.c_str(), &end, 10);
  if (end != t.c_str() + t.size() || errno == ERANGE) {
    throw std::invalid_argument("expected an integer, got " + excerpt(t));
  }
  return v;
}

std::uint64_t parse_uint(const std::string& text) {
  const std::string t = core::trim(text);
  if (t.empty() || t[0] == '-') throw std::invalid_argument("expected a non-negative integer, got " + excerpt(t));
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(t.c_str(), &end, 10);
  if (end != t.c_str() + t.size() || errno == ERANGE) {
    throw std::invalid_argument("expected a non-negative integer, got " + excerpt(t));
  }
  return v;
}

void check_range(double v, double lo, double hi, bool lo_open = false, bool hi_open = false) {
  if (v < lo || v > hi || (lo_open && v == lo) || (hi_open && v == hi)) {
    std::ostringstream os;
    os << "value " << core::format_number(v) << " is out of range " << (lo_open ? "(" : "[") << core::format_number(lo)
       << ", " << core::format_number(hi) << (hi_open ? ")" : "]");
    throw std::invalid_argument(os.str());
  }
}

template <class E>
struct EnumName {
  E value;
  const char* name;
};

template <class E>
E parse_enum(const std::string& text, const std::vector<EnumName<E>>& names) {
  const std::string t = core::trim(text);
  std::string choices;
  for (const auto& n : names) {
    if (t == n.name) return n.value;
    choices += (choices.empty() ? "" : ", ") + std::string(n.name);
  }
  throw std::invalid_argument(excerpt(t) + " is not one of: " + choices);
}

// A name of a registry whose entries have a name and a synopsis (the
// controllers, robots/controller.h; the block distributions,
// world/distribution.h); an unknown name is refused with the registered ones.
template <class Registry>
std::string parse_registry_name(const std::string& text, Registry registry) {
  const std::string t = core::trim(text);
  std::string names;
  for (const auto* e : registry) {
    if (e->name == t) return t;
    if (!names.empty()) names += ", ";
    names += e->name;
  }
  throw std::invalid_argument(excerpt(t) + " is not one of: " + names);
}

// "<what>, one of NAME: synopsis; ...; NAME: synopsis."
template <class Registry>
std::string registry_help(const std::string& what, Registry registry) {
  std::string h = what + ", one of";
  for (const auto* e : registry) {
    // Appended piece by piece: g++ 12 warns falsely (-Wrestrict) on " " + std::string(...).
    h += ' ';
    h += e->name;
    h += ": ";
    h += e->synopsis;
    h += ';';
  }
  h.back() = '.';
  return h;
}

std::string parse_controller(const std::string& text) {
  return parse_registry_name(text, robots::controller_registry());
}

template <class E>
std::string enum_name(E v, const std::vector<EnumName<E>>& names) {
  for (const auto& n : names) {
    if (n.value == v) return n.name;
  }
  return "?";
}

constexpr EnumName<EmptyTau> kEmptyTau[] = {{EmptyTau::kZero, "zero"}, {EmptyTau::kObserved, "observed"}};
constexpr EnumName<AcceptTau> kAcceptTau[] = {{AcceptTau::kReceived, "received"}, {AcceptTau::kReset, "reset"}};
constexpr EnumName<TickMode> kTickModes[] = {{TickMode::kSync, "sync"}, {TickMode::kAsync, "async"}};
constexpr EnumName<core::fm::Mode> kMathModes[] = {{core::fm::Mode::kLibm, "libm"},
                                                  {core::fm::Mode::kPortable, "portable"}};
constexpr EnumName<UpdateMode> kUpdateModes[] = {{UpdateMode::kSequential, "sequential"},
                                                 {UpdateMode::kTwoPhase, "two_phase"}};
constexpr EnumName<Deposit> kDeposits[] = {{Deposit::kBeforeDecay, "before_decay"},
                                           {Deposit::kAfterDecay, "after_decay"}};
constexpr EnumName<InaccuracyCount> kInaccuracyCounts[] = {{InaccuracyCount::kPerTick, "per_tick"},
                                                           {InaccuracyCount::kOnEntry, "on_entry"}};
constexpr EnumName<TauEncoding> kTauEncodings[] = {
    {TauEncoding::kRound, "round"}, {TauEncoding::kFloor, "floor"}, {TauEncoding::kTenths, "tenths"}};
constexpr EnumName<AcceptStates> kAcceptStates[] = {{AcceptStates::kAny, "any"},
                                                    {AcceptStates::kHasBlock, "has_block"}};
constexpr EnumName<TargetExclusion> kTargetExclusions[] = {{TargetExclusion::kNone, "none"},
                                                           {TargetExclusion::kBlockWidth, "block_width"}};
constexpr EnumName<robots::Retarget> kRetargets[] = {{robots::Retarget::kBelieved, "believed"},
                                                    {robots::Retarget::kNever, "never"}};
constexpr EnumName<robots::Arrival> kArrivals[] = {{robots::Arrival::kCell, "cell"},
                                                   {robots::Arrival::kPoint, "point"}};
constexpr EnumName<robots::NestDrop> kNestDrops[] = {{robots::NestDrop::kWhereItStands, "where_it_stands"},
                                                    {robots::NestDrop::kInside, "inside"}};
constexpr EnumName<robots::ClaimLanding> kClaimLandings[] = {{robots::ClaimLanding::kBelief, "belief"},
                                                            {robots::ClaimLanding::kStore, "store"}};
constexpr EnumName<Occlusion> kOcclusions[] = {{Occlusion::kNone, "none"}, {Occlusion::kBodies, "bodies"}};
constexpr EnumName<Physics> kPhysics[] = {{Physics::kDiscs, "discs"}, {Physics::kChipmunk, "chipmunk"}};
constexpr EnumName<CarryAvoidance> kCarryAvoidances[] = {{CarryAvoidance::kBlend, "blend"},
                                                         {CarryAvoidance::kSlide, "slide"}};
constexpr EnumName<robots::FootbotAvoidance> kFootbotAvoidances[] = {{robots::FootbotAvoidance::kBlend, "blend"},
                                                                     {robots::FootbotAvoidance::kFordyca, "fordyca"}};

using Setter = std::function<void(Scenario&, const std::string&)>;
using Getter = std::function<std::string(const Scenario&)>;

template <class F>
KeySpec real_key(std::string name, std::string unit, std::string help, F field, double lo, double hi,
                 bool lo_open = false, bool hi_open = false) {
  KeySpec k{std::move(name), std::move(unit), std::move(help),
            [=](Scenario& s, const std::string& v) {
              const double x = parse_double(v);
              check_range(x, lo, hi, lo_open, hi_open);
              field(s) = x;
            },
            [=](const Scenario& s) { return core::format_number(field(const_cast<Scenario&>(s))); }};
  k.range = KeySpec::Range{lo, hi, lo_open, false, hi_open};
  k.assign = [=](Scenario& s, double x) { field(s) = x; };
  return k;
}

template <class T, class F>
KeySpec int_key(std::string name, std::string unit, std::string help, F field, std::int64_t lo, std::int64_t hi) {
  KeySpec k{std::move(name), std::move(unit), std::move(help),
            [=](Scenario& s, const std::string& v) {
              const std::int64_t x = parse_int(v);
              if (x < lo || x > hi) {
                throw std::invalid_argument("value " + std::to_string(x) + " is out of range [" + std::to_string(lo) +
                                            ", " + std::to_string(hi) + "]");
              }
              field(s) = static_cast<T>(x);
            },
            [=](const Scenario& s) { return std::to_string(field(const_cast<Scenario&>(s))); }};
  k.range = KeySpec::Range{static_cast<double>(lo), static_cast<double>(hi), false, true};
  k.assign = [=](Scenario& s, double x) { field(s) = static_cast<T>(x); };
  return k;
}

template <class E, std::size_t N, class F>
KeySpec enum_key(std::string name, std::string help, F field, const EnumName<E> (&names)[N]) {
  const std::vector<EnumName<E>> table(std::begin(names), std::end(names));
  return KeySpec{std::move(name), "", std::move(help),
                 [=](Scenario& s, const std::string& v) { field(s) = parse_enum(v, table); },
                 [=](const Scenario& s) { return enum_name(field(const_cast<Scenario&>(s)), table); }};
}

// A text value must survive being written back to a scenario file (to_ini,
// run fingerprints): the INI reader ends a value at '#' and at a line break.
std::string text_value(const std::string& v) {
  const std::string t = core::trim(v);
  for (char c : t) {
    if (c == '#') throw std::invalid_argument("cannot hold '#' (scenario files read it as the start of a comment)");
    if (static_cast<unsigned char>(c) < 0x20) throw std::invalid_argument("cannot hold a control character");
  }
  return t;
}

template <class F>
KeySpec text_key(std::string name, std::string help, F field) {
  return KeySpec{std::move(name), "", std::move(help),
                 [=](Scenario& s, const std::string& v) { field(s) = text_value(v); },
                 [=](const Scenario& s) { return field(const_cast<Scenario&>(s)); }};
}

template <class F>
KeySpec bool_key(std::string name, std::string help, F field) {
  return KeySpec{std::move(name), "", std::move(help),
                 [=](Scenario& s, const std::string& v) {
                   const std::string x = core::trim(v);
                   if (x == "true") field(s) = true;
                   else if (x == "false") field(s) = false;
                   else throw std::invalid_argument(excerpt(x) + " is not one of: true, false");
                 },
                 [=](const Scenario& s) { return std::string(field(const_cast<Scenario&>(s)) ? "true" : "false"); }};
}

#define FIELD(expr) [](Scenario & s) -> auto& { return s.expr; }

// A key added after run fingerprints were fixed whose default is what the
// model did before: at that value it stays out of fingerprints.
void omit_at_default(KeySpec& k) {
  static const Scenario defaults;
  k.fingerprint_omits = k.get(defaults);
}

// The key table, one function a section, in the order `waggle keys` and
// base.ini list them.
constexpr double kBig = 1e9;  // "no upper bound" for a number key

void add_scenario_keys(std::vector<KeySpec>& t) {
  t.push_back(text_key("scenario.name", "name of the condition, used in tables and output folders", FIELD(name)));
  t.push_back(text_key("scenario.description", "one line describing the condition", FIELD(description)));
  t.push_back(text_key("scenario.reading",
                       "reading the condition runs under when the command gives no --reading: its keys are "
                       "defaults beneath the files above the one naming it (base.ini: text; spec: none); the "
                       "resolved values, not the name, make a run's fingerprint",
                       FIELD(reading)));
  t.back().in_fingerprint = false;
  // scenario.base is handled by the loader (it names a file, not a value).
  t.push_back(KeySpec{"scenario.base", "", "scenario file this one extends (relative to it)",
                      [](Scenario&, const std::string&) {}, [](const Scenario&) { return std::string(); }});
}

void add_arena_keys(std::vector<KeySpec>& t) {
  t.push_back(real_key("arena.width", "m", "arena width (x)", FIELD(model.arena.width_m), 0, kBig, true));
  t.push_back(real_key("arena.height", "m", "arena height (y)", FIELD(model.arena.height_m), 0, kBig, true));
  t.push_back(real_key("arena.cell", "m", "grid cell side; at most 256 cells a side", FIELD(model.arena.cell_m), 0,
                       kBig, true));
  t.push_back(real_key("arena.nest_center_x", "m", "nest centre x (robots know it: the light)",
                       FIELD(model.arena.nest_center_x_m), 0, kBig));
  t.push_back(real_key("arena.nest_center_y", "m", "nest centre y", FIELD(model.arena.nest_center_y_m), 0, kBig));
  t.push_back(
      real_key("arena.nest_width", "m", "nest rectangle width", FIELD(model.arena.nest_width_m), 0, kBig, true));
  t.push_back(
      real_key("arena.nest_height", "m", "nest rectangle height", FIELD(model.arena.nest_height_m), 0, kBig, true));
  t.push_back(KeySpec{"arena.distribution", "", registry_help("block distribution", world::distribution_registry()),
                      [](Scenario& s, const std::string& v) {
                        s.model.arena.distribution = parse_registry_name(v, world::distribution_registry());
                      },
                      [](const Scenario& s) { return s.model.arena.distribution; }});
  t.push_back(real_key("arena.source_x0", "m", "single source: cells with centre x in [x0, x1)",
                       FIELD(model.arena.source_x0_m), 0, kBig));
  t.push_back(real_key("arena.source_x1", "m", "single source: upper x bound (exclusive)",
                       FIELD(model.arena.source_x1_m), 0, kBig));
  t.push_back(real_key("arena.source_y0", "m", "single source: cells with centre y in [y0, y1)",
                       FIELD(model.arena.source_y0_m), 0, kBig));
  t.push_back(real_key("arena.source_y1", "m", "single source: upper y bound (exclusive)",
                       FIELD(model.arena.source_y1_m), 0, kBig));
  t.push_back(int_key<int>("arena.blocks", "blocks", "number of blocks (ids 1..N, N <= 255); constant over a run",
                           FIELD(model.arena.blocks), 1, 255));
  t.push_back(int_key<int>("arena.powerlaw_clusters", "clusters", "powerlaw: number of clusters",
                           FIELD(model.arena.powerlaw_clusters), 1, world::kMaxPowerlawClusters));
  t.push_back(real_key("arena.powerlaw_exponent", "", "powerlaw: exponent of the cluster size law",
                       FIELD(model.arena.powerlaw_exponent), 0, world::kMaxPowerlawExponent, true));
}

void add_robots_keys(std::vector<KeySpec>& t) {
  t.push_back(int_key<int>("robots.count", "robots", "number of robots", FIELD(model.robots.count), 1, kMaxRobots));
  t.push_back(real_key("robots.radius", "m", "body radius (discs)", FIELD(model.robots.radius_m), 0, kMaxRadiusM, true));
  t.push_back(real_key("robots.max_speed", "m/s", "top speed (carrying to the nest)", FIELD(model.robots.max_speed_mps),
                       0, robots::kMaxSpeedMps, true));
  t.push_back(real_key("robots.explore_speed", "m/s", "speed of the exploring random walk",
                       FIELD(model.robots.explore_speed_mps), 0, robots::kMaxSpeedMps, true));
  t.push_back(real_key("robots.heading_noise", "deg", "bound of the per-tick heading change while exploring",
                       FIELD(model.robots.heading_noise_deg), 0, robots::kMaxHeadingNoiseDeg));
  t.push_back(
      real_key("robots.sense", "m", "obstacle sensing distance beyond the body", FIELD(model.robots.sense_m), 0,
                       robots::kMaxSenseM));
  t.push_back(int_key<int>("robots.los_cells", "cells", "line of sight: N x N cells centred on the robot (odd)",
                           FIELD(model.robots.los_cells), 1, robots::kMaxLosCells));
  t.push_back(enum_key("robots.physics",
                       "how bodies move: discs (kinematic discs that stop short of each other and the walls) or "
                       "chipmunk (ARGoS's foot-bot on the Chipmunk 7 engine: bodies that push, a differential "
                       "drive with a force limit, wheel speeds capped at 0.1 m/s; needs run.mode = sync; steering on "
                       "it is not yet the paper's, docs/model.md)",
                       FIELD(model.robots.physics), kPhysics));
  omit_at_default(t.back());
  t.push_back(enum_key("robots.footbot_avoidance",
                       "with physics = chipmunk: blend (the disc model's avoidance, steered by wheel speeds) or "
                       "fordyca (FORDYCA's own motion on the foot-bot's 24 proximity sensors: its wander, avoidance, "
                       "arrival and phototaxis forces, its drive and its collision states; its forces set the "
                       "speeds; jams at the nest's edge in crowds, docs/model.md)",
                       FIELD(model.robots.footbot_avoidance), kFootbotAvoidances));
  omit_at_default(t.back());
  t.push_back(real_key("robots.start_x0", "m", "start region x lower bound", FIELD(model.robots.start_x0_m), 0, kBig));
  t.push_back(real_key("robots.start_x1", "m", "start region x upper bound", FIELD(model.robots.start_x1_m), 0, kBig));
  t.push_back(real_key("robots.start_y0", "m", "start region y lower bound", FIELD(model.robots.start_y0_m), 0, kBig));
  t.push_back(real_key("robots.start_y1", "m", "start region y upper bound", FIELD(model.robots.start_y1_m), 0, kBig));
  t.push_back(KeySpec{
      "robots.penalty", "ticks",
      "manipulation penalty on pickup and drop: sine (floor(50 sin(2 pi 0.01 t) + 50), >= 1), constant N, none",
      [](Scenario& s, const std::string& v) {
        const std::string x = core::trim(v);
        if (x == "sine") {
          s.model.robots.penalty = PenaltyKind::kSine;
        } else if (x == "none") {
          s.model.robots.penalty = PenaltyKind::kNone;
        } else if (x.rfind("constant", 0) == 0) {
          const std::int64_t n = parse_int(x.substr(8));
          if (n < 0 || n > 1'000'000) throw std::invalid_argument("constant penalty must be in [0, 1000000] ticks");
          s.model.robots.penalty = PenaltyKind::kConstant;
          s.model.robots.penalty_constant_ticks = static_cast<int>(n);
        } else {
          throw std::invalid_argument("'" + x + "' is not one of: sine, none, constant N");
        }
      },
      [](const Scenario& s) -> std::string {
        switch (s.model.robots.penalty) {
          case PenaltyKind::kSine: return "sine";
          case PenaltyKind::kNone: return "none";
          case PenaltyKind::kConstant: return "constant " + std::to_string(s.model.robots.penalty_constant_ticks);
        }
        return "?";
      }});
  t.push_back(int_key<int>("robots.nest_drop_ticks", "ticks", "ticks moved inside the nest before dropping",
                           FIELD(model.robots.nest_drop_ticks), 0, robots::kMaxNestDropTicks));
  t.push_back(enum_key("robots.target_exclusion",
                       "none: any believed block can be the target; block_width: skip blocks within one block width "
                       "of the robot, as FORDYCA's block selector does",
                       FIELD(model.robots.target_exclusion), kTargetExclusions));
  t.push_back(enum_key("robots.carry_avoidance",
                       "a carrier meeting robots or walls ahead: blend (turn away, as every robot does) or slide "
                       "(drop the goal direction's part into the obstacles and slide along a crowd's edge to the nest)",
                       FIELD(model.robots.carry_avoidance), kCarryAvoidances));
  t.push_back(real_key("robots.claim_width", "m",
                       "with target_exclusion = block_width: the exclusion of a block known only from a claim (0: "
                       "the block width; FORDYCA makes a claim's block a 1 m cube, both versions)",
                       FIELD(model.robots.claim_width_m), 0, robots::kMaxClaimWidthM));
  omit_at_default(t.back());
  t.push_back(enum_key("robots.retarget",
                       "a robot heading for a block: believed (checks every tick that it still believes in it, "
                       "and chooses again if not; FORDYCA 65f9cedf checks that the id is still stored) or never "
                       "(committed until it arrives; FORDYCA ace84533)",
                       FIELD(model.robots.retarget), kRetargets));
  omit_at_default(t.back());
  t.push_back(enum_key("robots.arrival",
                       "when a robot has reached its target: cell (it is in the target's cell) or point (its "
                       "centre is within robots.arrival_tolerance of the cell's centre; FORDYCA's vector "
                       "controller)",
                       FIELD(model.robots.arrival), kArrivals));
  omit_at_default(t.back());
  t.push_back(real_key("robots.arrival_tolerance", "m",
                       "arrival = point: the distance that counts as arrived (FORDYCA's kBLOCK_ARRIVAL_TOL, 0.02)",
                       FIELD(model.robots.arrival_tolerance_m), 0, robots::kMaxArrivalToleranceM, true));
  omit_at_default(t.back());
  t.push_back(bool_key("robots.pickup_on_way",
                       "true: a robot heading for a block picks up any block in its cell on the way; false: only "
                       "its target (FORDYCA's vector controller does not look at the ground while it travels)",
                       FIELD(model.robots.pickup_on_way)));
  omit_at_default(t.back());
  t.push_back(enum_key("robots.nest_drop",
                       "where the drop may begin after the in-nest ticks: where_it_stands (wherever the robot is "
                       "then) or inside (its centre in the nest; one pushed out steers back in first: FORDYCA "
                       "starts the drop only while its ground sensor reads the nest)",
                       FIELD(model.robots.nest_drop), kNestDrops));
  omit_at_default(t.back());
}

void add_memory_keys(std::vector<KeySpec>& t) {
  t.push_back(real_key("memory.rho", "1/tick", "pheromone decay: tau <- (1 - rho) tau per tick",
                       FIELD(model.memory.rho), 0, 1));
  t.push_back(real_key("memory.forget_below", "", "a belief with 0 < tau below this reverts to Unknown",
                       FIELD(model.memory.forget_below), 0, 1, false, true));
  t.push_back(enum_key("memory.empty_tau",
                       "tau of an observed empty cell: zero (FORDYCA) or observed (1, decays; the paper: every cell's "
                       "pheromone decays \"after n time steps ... in which robot k does not see the given cell\")",
                       FIELD(model.memory.empty_tau), kEmptyTau));
  t.push_back(enum_key("memory.deposit",
                       "order within a tick: before_decay (observe, then decay: a cell in view carries 1 - rho when "
                       "the robot communicates) or after_decay (the paper's Eq. 1, tau(t+1) = (1 - rho) tau(t) + "
                       "delta tau: a cell in view is at 1)",
                       FIELD(model.memory.deposit), kDeposits));
}

void add_inaccuracy_keys(std::vector<KeySpec>& t) {
  t.push_back(enum_key("inaccuracy.count",
                       "per_tick: a known wrong cell counts on every tick it is in view; on_entry: once, \"when cell "
                       "(i,j) enters robot k's line of sight\" (the paper)",
                       FIELD(model.inaccuracy.count), kInaccuracyCounts));
}

void add_comm_keys(std::vector<KeySpec>& t) {
  t.push_back(KeySpec{"comm.controller", "", registry_help("the robots' controller", robots::controller_registry()),
                      [](Scenario& s, const std::string& v) { s.model.comm.controller = parse_controller(v); },
                      [](const Scenario& s) { return s.model.comm.controller; }});
  t.push_back(
      real_key("comm.beta_send", "", "probability of sending a packet in a tick", FIELD(model.comm.beta_send), 0, 1));
  t.push_back(real_key("comm.beta_receive", "", "probability of integrating the tick's received batch",
                       FIELD(model.comm.beta_receive), 0, 1));
  t.push_back(enum_key("comm.accept_tau", "tau given to an accepted cell: received (tau_s) or reset (1.0, FORDYCA)",
                       FIELD(model.comm.accept_tau), kAcceptTau));
  t.push_back(real_key("comm.min_tau", "", "reject packets whose tau is below this (FORDYCA used 0.1)",
                       FIELD(model.comm.min_tau), 0, 1));
  t.push_back(bool_key("comm.relay",
                       "true: a robot describes a cell it knows only from a claim like any other (claims are "
                       "relayed; FORDYCA ace84533); false: such a cell is sent as Unknown (never relayed). A claim "
                       "in the store (comm.claims = store) is never sent either way",
                       FIELD(model.comm.relay)));
  omit_at_default(t.back());
  t.push_back(enum_key("comm.claims",
                       "where an accepted block claim lands: belief (the grid cell, like an own sighting, until "
                       "sight corrects it; FORDYCA ace84533) or store (a per-robot claim store keyed by block id, "
                       "tau refreshed on every hearing, never corrected by sight of its cell or a failed arrival, "
                       "never sent; FORDYCA 65f9cedf; robots/belief_grid.h)",
                       FIELD(model.comm.claims), kClaimLandings));
  omit_at_default(t.back());
  t.push_back(bool_key("comm.entity_zero",
                       "true: a block claim with entity byte 0 is a claim about block 0 (FORDYCA's ids start at 0, "
                       "ace84533 and 65f9cedf accept it); false: it is malformed (waggle's ids start at 1). Changes "
                       "nothing in a swarm of waggle's own robots, whose claims never carry 0",
                       FIELD(model.comm.entity_zero_is_block)));
  omit_at_default(t.back());
  t.push_back(bool_key("comm.stale_quantized",
                       "stale test at packet resolution: reject when byte(tau_sent) <= round(255 tau_own) (true/false)",
                       FIELD(model.comm.stale_quantized)));

  t.push_back(enum_key("comm.tau_encoding",
                       "pheromone byte: round (round(255 tau); a relayed claim can stay as fresh as the sighting), "
                       "floor (floor(255 tau); a relayed claim never looks fresher), tenths (FORDYCA's uint8(10 tau), "
                       "read as byte / 10)",
                       FIELD(model.comm.tau_encoding), kTauEncodings));
  t.push_back(enum_key("comm.accept_states",
                       "packets integrated: any state, or has_block (block claims only: FORDYCA keeps state > 2)",
                       FIELD(model.comm.accept_states), kAcceptStates));
}

void add_channel_keys(std::vector<KeySpec>& t) {
  t.push_back(text_key("channel.spec",
                       "channel model: ideal, or stages like 'range(2) | bernoulli(0.1) | delay(const, 200ms)'",
                       FIELD(model.channel.spec)));
  t.push_back(
      real_key("channel.range", "m", "radio range used by 'ideal'", FIELD(model.channel.range_m), 0, kBig, true));
  t.push_back(enum_key("channel.occlusion",
                       "bodies: robot bodies block links (ARGoS's range-and-bearing default), an occlude stage put "
                       "in front of channel.spec unless it has one, so a study that sets channel.spec keeps a "
                       "reading's occlusion; none: only channel.spec decides",
                       FIELD(model.channel.occlusion), kOcclusions));
  omit_at_default(t.back());
}

void add_run_keys(std::vector<KeySpec>& t) {
  t.push_back(int_key<std::int64_t>("run.ticks", "ticks", "length of a run", FIELD(model.run.ticks), 1, kMaxTicks));
  t.push_back(int_key<std::int64_t>("run.tick_ms", "ms", "tick length", FIELD(model.run.tick_ms), 1, kMaxTickMs));
  t.push_back(int_key<std::int64_t>("run.sample_every", "ticks", "metrics sampling interval",
                                    FIELD(model.run.sample_every_ticks), 1, kMaxSampleEvery));
  t.push_back(enum_key("run.mode", "sync (one tick event for all robots) or async (each robot its own phase)",
                       FIELD(model.run.mode), kTickModes));
  t.push_back(enum_key("run.update",
                       "sync ticks: sequential (each robot perceives, talks and acts in turn, seeing this tick's "
                       "moves of the robots before it) or two_phase (all sense and decide on the state the tick "
                       "began with, then act in id order; what run.threads splits)",
                       FIELD(model.run.update), kUpdateModes));
  omit_at_default(t.back());
  t.push_back(int_key<int>("run.threads", "threads",
                           "threads inside one run (needs run.update = two_phase); results are the same at any "
                           "count, so it is no part of a run's fingerprint",
                           FIELD(model.run.threads), 1, kMaxThreads));
  t.back().in_fingerprint = false;
  t.push_back(enum_key("run.math",
                       "the model's exp, log, pow, sin, cos, atan2 and hypot: portable (core/fmath.h: the same "
                       "bits on every IEEE-754 machine and C library) or libm (the C library's, whose last bits "
                       "can differ between machines and C libraries; the model's math before this key existed)",
                       FIELD(model.run.math), kMathModes));
  t.back().fingerprint_omits = "libm";  // the model's math before the key existed (its default since: portable)
  t.push_back(KeySpec{"run.seed", "", "base seed; run i uses a seed derived from (seed, scenario name, i)",
                      [](Scenario& s, const std::string& v) { s.model.run.seed = parse_uint(v); },
                      [](const Scenario& s) { return std::to_string(s.model.run.seed); }});
  t.push_back(int_key<int>("run.runs", "runs", "number of replications", FIELD(runs), 1, 100'000));
}

void add_output_keys(std::vector<KeySpec>& t) {
  t.push_back(text_key("output.pcap", "write each run's transmissions to this pcap file in its run folder ('' = off; each record a 12-byte "
                       "header with the sender, then the frame: tools/wireshark/waggle.lua)",
                       FIELD(pcap_path)));
  t.push_back(text_key("output.trace", "write each run's link verdicts to this CSV in its run folder ('' = off)",
                       FIELD(trace_path)));
  // Added after run fingerprints were fixed: at their defaults they stay out
  // of them, so journalled runs and sweeps resume.
  t.push_back(text_key("output.record",
                       "record each run for `waggle view` to this file in its run folder ('' = off; the "
                       "format: src/experiment/recording.h)",
                       FIELD(record_path)));
  omit_at_default(t.back());
  t.push_back(int_key<int>("output.record_every", "ticks", "ticks between recorded frames", FIELD(record_every), 1,
                           100'000'000));
  omit_at_default(t.back());
  t.push_back(text_key("output.record_beliefs",
                       "robots whose belief grids are recorded every recorded frame: ids separated by commas "
                       "(0,5,7), all, or -1 (none)",
                       FIELD(record_beliefs)));
  omit_at_default(t.back());
}

std::vector<KeySpec> build_table() {
  std::vector<KeySpec> t;
  add_scenario_keys(t);
  add_arena_keys(t);
  add_robots_keys(t);
  add_memory_keys(t);
  add_inaccuracy_keys(t);
  add_comm_keys(t);
  add_channel_keys(t);
  add_run_keys(t);
  add_output_keys(t);
  return t;
}

#undef FIELD

const KeySpec* find_key(const std::string& name) {
  for (const KeySpec& k : key_table()) {
    if (k.name == name) return &k;
  }
  return nullptr;
}

}  // namespace

std::string parse_controller_name(const std::string& text) { return parse_controller(text); }

const std::vector<KeySpec>& key_table() {
  static const std::vector<KeySpec> table = build_table();
  return table;
}

void apply_key(Scenario& s, const std::string& key, const std::string& value, const std::string& where) {
  const KeySpec* k = find_key(key);
  if (k == nullptr) {
    std::string hint;
    const auto dot = key.find('.');
    if (dot == std::string::npos) hint = " (keys are section.key, e.g. comm.beta_send)";
    throw ScenarioError(where + ": unknown key " + excerpt(key) + hint + "; `waggle keys` lists every key");
  }
  if (key == "scenario.base") {
    throw ScenarioError(where + ": scenario.base names a file and is read only from a scenario file (its base is "
                        "loaded before its own values); name the base file in the scenario instead");
  }
  try {
    k->set(s, value);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(where + ": " + key + ": " + e.what());
  }
  s.origin[key] = Scenario::KeyOrigin{where, ++s.settings};
}

}  // namespace waggle::scenario
