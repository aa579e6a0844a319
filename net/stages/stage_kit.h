#pragma once
// What a channel stage's file needs, and the registry that lists the stages.
// Internal to net/: the parser (net/channel_parser.cc) and the stage files
// (net/stages/*.cc) include it; users of the radio include net/channel.h.
//
// Adding a stage: write net/stages/NAME.cc with the Stage subclass (see
// net/channel.h for its contract), a factory reading its parameters through
// StageArgs, and `extern const StageEntry kStage_NAME{...}`; add one line
// WAGGLE_STAGE(NAME) to net/stages/list.h; document it in net/channel.h's
// grammar table. Tests/net's registry test parses every entry's example,
// checks that it round-trips through describe() and that the header
// documents it.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/number.h"
#include "core/rng.h"
#include "core/time.h"
#include "net/channel.h"

namespace waggle::net {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline std::string fmt_time(core::Time t) { return t.to_string(); }

// latency + d, saturating at kMaxLatency (and never overflowing, whatever a
// stage put in `latency`). REQUIRES: d >= 0.
core::Time add_latency(core::Time latency, core::Time d);

// A drawn delay in nanoseconds as a time in [0, kMaxLatency]: the tail beyond
// the maximum (and a NaN, which no draw should give) is cut at the maximum.
core::Time drawn_delay(double ns);

// Drops the link, recording the first stage that did.
inline void drop(Verdict& v, std::uint8_t self) {
  if (v.delivered) {
    v.delivered = false;
    v.cause = self;
  }
}

// Base of stages that keep one random stream per link.
class RandomStage : public Stage {
 public:
  bool stateful() const override { return true; }
  void add_link(std::size_t link, core::Rng rng) override {
    if (rngs_.size() <= link) rngs_.resize(link + 1, rng);
    rngs_[link] = rng;
  }

 protected:
  std::vector<core::Rng> rngs_;
};

// One parameter as written: `key = value` or a positional `value`.
struct StageArg {
  std::string_view key;  // empty for a positional argument
  std::string_view value;
  std::size_t col = 0;  // 1-based column of the argument (key or value)
  std::size_t len = 0;
  std::size_t value_col = 0;
  bool used = false;
};

// One stage as written: its name and parameters, with their columns.
struct StageText {
  std::string_view name;
  std::size_t col = 0;
  std::size_t len = 0;
  std::vector<StageArg> args;
  std::size_t close_col = 0;  // column of ')' (or end of the name if none)
};

// The range a real parameter must lie in; an open end excludes its bound.
struct Bounds {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;
  bool hi_open = false;
};

// Typed access to one stage's parameters, by position or by name. Every
// error is a ChannelSpecError pointing at the offending text.
class StageArgs {
 public:
  StageArgs(std::string_view spec, StageText& st, const ChannelDefaults& defaults)
      : spec_(spec), st_(st), defaults_(defaults) {}

  // The argument at `pos` (if positional) or named `key`; nullptr if absent.
  // Marks it used.
  StageArg* find(std::size_t pos, std::string_view key);
  bool has(std::string_view key) const;

  // A number with an optional unit (which must be `unit`) within `bounds`;
  // `dflt` when absent (an error if there is none; `what` describes it).
  double real(std::size_t pos, std::string_view key, std::optional<double> dflt,
              const Bounds& bounds, std::string_view unit, std::string_view what);
  double prob(std::size_t pos, std::string_view key, std::optional<double> dflt = std::nullopt);
  // A time with a unit (ns, us, ms, s; 0 may omit it), >= 0 or > 0 with
  // `positive`, at most kMaxLatency.
  core::Time time(std::size_t pos, std::string_view key, std::optional<core::Time> dflt,
                  bool positive);
  int integer(std::size_t pos, std::string_view key, std::optional<int> dflt, int lo, int hi);
  std::string_view word(std::size_t pos, std::string_view key, std::string_view what);
  // REQUIRES: the argument exists (found before).
  StageArg& arg_of(std::size_t pos, std::string_view key);

  // Every argument must have been used.
  void finish() const;

  [[noreturn]] void fail(std::size_t col, std::size_t len, const std::string& msg) const;
  // An error spanning the whole stage as written.
  [[noreturn]] void fail_stage(const std::string& msg) const;
  [[noreturn]] void missing(std::string_view key, std::string_view what) const;
  [[noreturn]] void bad(const StageArg& a, const std::string& msg) const;

  const StageText& text() const { return st_; }
  const ChannelDefaults& defaults() const { return defaults_; }

 private:
  std::pair<double, std::string_view> number(const StageArg& a, std::string_view key) const;

  std::string_view spec_;
  StageText& st_;
  const ChannelDefaults& defaults_;
};

using StageFactory = std::unique_ptr<Stage> (*)(StageArgs&);

// One stage the parser knows.
struct StageEntry {
  std::string_view name;      // the spec name
  std::string_view synopsis;  // one line for `waggle channel stages`
  std::string_view example;   // a spec of it that parses (tested)
  StageFactory make;
};

// Every stage, in the order of net/stages/list.h.
const std::vector<const StageEntry*>& stage_registry();
const StageEntry* find_stage(std::string_view name);

// The stages the parser adds itself: range in front, a constant delay at the end.
std::unique_ptr<Stage> make_range_stage(double r_m);
std::unique_ptr<Stage> make_const_delay_stage(core::Time d);

}  // namespace waggle::net
