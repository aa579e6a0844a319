// The channel spec parser (grammar in net/channel.h): splits a spec into
// stages, reads each stage's parameters through StageArgs, and builds the
// pipeline from the stage registry (net/stages/).

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>

#include "core/number.h"
#include "net/channel.h"
#include "net/stages/stage_kit.h"

namespace waggle::net {

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

class Parser {
 public:
  explicit Parser(std::string_view spec) : spec_(spec) {}

  [[noreturn]] void fail(std::size_t col, std::size_t len, const std::string& msg) const {
    throw ChannelSpecError(spec_, col, len, msg);
  }

  // Trims [b, e) of spaces.
  void trim(std::size_t& b, std::size_t& e) const {
    while (b < e && is_space(spec_[b])) ++b;
    while (e > b && is_space(spec_[e - 1])) --e;
  }

  std::vector<StageText> split() const {
    std::vector<StageText> out;
    std::size_t start = 0;
    int depth = 0;
    for (std::size_t i = 0; i <= spec_.size(); ++i) {
      const char c = i < spec_.size() ? spec_[i] : '|';
      if (c == '(') {
        if (depth > 0) fail(i + 1, 1, "nested '('");
        ++depth;
      } else if (c == ')') {
        if (depth == 0) fail(i + 1, 1, "unmatched ')'");
        --depth;
      } else if (c == '|') {
        if (depth > 0) {
          if (i == spec_.size()) fail(spec_.size() + 1, 1, "missing ')'");
          fail(i + 1, 1, "'|' inside a parameter list (missing ')')");
        }
        out.push_back(stage(start, i));
        start = i + 1;
      }
    }
    return out;
  }

  StageText stage(std::size_t b, std::size_t e) const {
    trim(b, e);
    if (b == e)
      fail(b + 1, 1, b >= spec_.size() && out_empty_hint(b) ? "empty spec" : "empty stage");
    StageText st;
    std::size_t i = b;
    while (i < e && (std::isalnum(static_cast<unsigned char>(spec_[i])) || spec_[i] == '_')) ++i;
    st.name = spec_.substr(b, i - b);
    st.col = b + 1;
    st.len = std::max<std::size_t>(i - b, 1);
    if (st.name.empty()) fail(b + 1, 1, "expected a stage name");
    std::size_t j = i;
    while (j < e && is_space(spec_[j])) ++j;
    if (j == e) {
      st.close_col = i + 1;
      return st;
    }
    if (spec_[j] != '(')
      fail(j + 1, e - j, "expected '(' or '|' after stage \"" + std::string(st.name) + "\"");
    const std::size_t open = j;
    const std::size_t close = spec_.find(')', open);  // split() guarantees one before e
    if (close == std::string_view::npos || close >= e) fail(e + 1, 1, "missing ')'");
    if (close + 1 != e) fail(close + 2, e - close - 1, "unexpected text after ')'");
    st.close_col = close + 1;
    // Arguments.
    std::size_t a = open + 1;
    bool any = false;
    for (std::size_t k = open + 1; k <= close; ++k) {
      if (k == close || spec_[k] == ',') {
        std::size_t ab = a, ae = k;
        trim(ab, ae);
        if (ab == ae) {
          if (k == close && !any) break;  // "name()"
          fail(ab + 1, 1, "empty parameter");
        }
        any = true;
        StageArg arg;
        arg.col = ab + 1;
        arg.len = ae - ab;
        const std::size_t eq = spec_.substr(ab, ae - ab).find('=');
        if (eq != std::string_view::npos) {
          std::size_t kb = ab, ke = ab + eq, vb = ab + eq + 1, ve = ae;
          trim(kb, ke);
          trim(vb, ve);
          if (kb == ke) fail(ab + 1, 1, "missing parameter name before '='");
          if (vb == ve) fail(ab + eq + 1, 1, "missing value after '='");
          arg.key = spec_.substr(kb, ke - kb);
          arg.value = spec_.substr(vb, ve - vb);
          arg.value_col = vb + 1;
        } else {
          arg.value = spec_.substr(ab, ae - ab);
          arg.value_col = ab + 1;
        }
        if (arg.key.empty() && !st.args.empty() && !st.args.back().key.empty()) {
          fail(arg.col, arg.len, "positional parameter after a named one");
        }
        st.args.push_back(arg);
        a = k + 1;
      }
    }
    return st;
  }

  bool out_empty_hint(std::size_t) const {
    for (char c : spec_) {
      if (!is_space(c)) return false;
    }
    return true;
  }

  std::string_view spec() const { return spec_; }

 private:
  std::string_view spec_;
};

}  // namespace

// ---------------------------------------------------------------------------
// StageArgs

void StageArgs::fail(std::size_t col, std::size_t len, const std::string& msg) const {
  throw ChannelSpecError(spec_, col, len, msg);
}

void StageArgs::fail_stage(const std::string& msg) const {
  fail(st_.col, st_.close_col - st_.col + 1, msg);
}

StageArg* StageArgs::find(std::size_t pos, std::string_view key) {
  StageArg* named = nullptr;
  std::size_t positional = 0;
  for (StageArg& a : st_.args) {
    if (a.key.empty()) {
      if (positional == pos) named = &a;
      ++positional;
    }
  }
  for (StageArg& a : st_.args) {
    if (a.key == key) {
      if (named != nullptr)
        fail(a.col, a.len, "parameter \"" + std::string(key) + "\" given twice");
      named = &a;
    }
  }
  if (named != nullptr) named->used = true;
  return named;
}

bool StageArgs::has(std::string_view key) const {
  for (const StageArg& a : st_.args) {
    if (a.key == key) return true;
  }
  return false;
}

void StageArgs::missing(std::string_view key, std::string_view what) const {
  fail(st_.close_col, 1,
       std::string(st_.name) + ": missing parameter \"" + std::string(key) + "\" (" +
           std::string(what) + ")");
}

void StageArgs::bad(const StageArg& a, const std::string& msg) const {
  fail(a.value_col, a.value.size(), std::string(st_.name) + ": " + msg);
}

std::pair<double, std::string_view> StageArgs::number(const StageArg& a,
                                                      std::string_view key) const {
  double v = 0.0;
  const char* b = a.value.data();
  const char* e = b + a.value.size();
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr == b) {
    bad(a, "parameter \"" + std::string(key) + "\" expects a number, got \"" +
               std::string(a.value) + "\"");
  }
  if (!std::isfinite(v)) bad(a, "parameter \"" + std::string(key) + "\" must be finite");
  std::string_view suffix(r.ptr, static_cast<std::size_t>(e - r.ptr));
  while (!suffix.empty() && is_space(suffix.front())) suffix.remove_prefix(1);
  return {v, suffix};
}

double StageArgs::real(std::size_t pos, std::string_view key, std::optional<double> dflt,
                       const Bounds& bounds, std::string_view unit, std::string_view what) {
  StageArg* a = find(pos, key);
  if (a == nullptr) {
    if (!dflt) missing(key, what);
    return *dflt;
  }
  auto [v, suffix] = number(*a, key);
  if (!suffix.empty() && suffix != unit) {
    bad(*a, "parameter \"" + std::string(key) + "\": bad unit \"" + std::string(suffix) + "\"" +
                (unit.empty() ? std::string(" (no unit expected)")
                              : " (expected " + std::string(unit) + ")"));
  }
  const bool below = bounds.lo_open ? !(v > bounds.lo) : !(v >= bounds.lo);
  const bool above = bounds.hi_open ? !(v < bounds.hi) : !(v <= bounds.hi);
  if (below || above) {
    bad(*a, "parameter \"" + std::string(key) + "\" = " + std::string(a->value) +
                " is out of range " + (bounds.lo_open ? "(" : "[") + core::format_number(bounds.lo) + ", " +
                (std::isinf(bounds.hi) ? std::string("inf") : core::format_number(bounds.hi)) +
                (bounds.hi_open ? ")" : "]"));
  }
  return v;
}

double StageArgs::prob(std::size_t pos, std::string_view key, std::optional<double> dflt) {
  return real(pos, key, dflt, {0.0, 1.0, false, false}, "", "a probability in [0, 1]");
}

core::Time StageArgs::time(std::size_t pos, std::string_view key, std::optional<core::Time> dflt,
                           bool positive) {
  StageArg* a = find(pos, key);
  if (a == nullptr) {
    if (!dflt) missing(key, "a time with a unit: ns, us, ms or s");
    return *dflt;
  }
  auto [v, suffix] = number(*a, key);
  double scale = 0.0;
  if (suffix == "ns")
    scale = 1.0;
  else if (suffix == "us")
    scale = 1e3;
  else if (suffix == "ms")
    scale = 1e6;
  else if (suffix == "s")
    scale = 1e9;
  else if (suffix.empty() && v == 0.0)
    scale = 1.0;
  else if (suffix.empty())
    bad(*a, "parameter \"" + std::string(key) + "\" needs a time unit (ns, us, ms or s)");
  else
    bad(*a, "parameter \"" + std::string(key) + "\": bad unit \"" + std::string(suffix) +
                "\" (expected ns, us, ms or s)");
  const double ns = v * scale;
  if (positive ? !(ns > 0.0) : !(ns >= 0.0)) {
    bad(*a, "parameter \"" + std::string(key) + "\" must be " + (positive ? "> 0" : ">= 0"));
  }
  if (ns > static_cast<double>(kMaxLatency.count_ns())) {
    bad(*a, "parameter \"" + std::string(key) + "\" = " + std::string(a->value) +
                " is too large (at most " + kMaxLatency.to_string() + ")");
  }
  const core::Time t = core::Time::ns(std::llround(ns));
  // Times are whole nanoseconds: a positive time that rounds to 0 is refused like 0.
  if (positive && !(t > core::Time{})) {
    bad(*a, "parameter \"" + std::string(key) + "\" must be > 0 (at least 1ns once rounded)");
  }
  return t;
}

int StageArgs::integer(std::size_t pos, std::string_view key, std::optional<int> dflt, int lo,
                       int hi) {
  StageArg* a = find(pos, key);
  if (a == nullptr) {
    if (!dflt) missing(key, "an integer");
    return *dflt;
  }
  int v = 0;
  const char* b = a->value.data();
  const char* e = b + a->value.size();
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e) {
    bad(*a, "parameter \"" + std::string(key) + "\" expects an integer, got \"" +
                std::string(a->value) + "\"");
  }
  if (v < lo || v > hi) {
    bad(*a, "parameter \"" + std::string(key) + "\" = " + std::string(a->value) +
                " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return v;
}

std::string_view StageArgs::word(std::size_t pos, std::string_view key, std::string_view what) {
  StageArg* a = find(pos, key);
  if (a == nullptr) missing(key, what);
  return a->value;
}

StageArg& StageArgs::arg_of(std::size_t pos, std::string_view key) { return *find(pos, key); }

void StageArgs::finish() const {
  for (const StageArg& a : st_.args) {
    if (!a.used) {
      if (!a.key.empty())
        fail(a.col, a.len,
             std::string(st_.name) + ": unknown parameter \"" + std::string(a.key) + "\"");
      fail(a.col, a.len, std::string(st_.name) + ": too many parameters");
    }
  }
}

std::unique_ptr<Channel> parse_channel(std::string_view spec, const ChannelDefaults& defaults) {
  if (!(defaults.range_m > 0.0) || !std::isfinite(defaults.range_m)) {
    throw std::invalid_argument("channel default range must be a positive finite number of metres");
  }
  if (defaults.latency < core::Time{} || defaults.latency > kMaxLatency) {
    throw std::invalid_argument("channel default latency must be in [0, " +
                                kMaxLatency.to_string() + "], got " + defaults.latency.to_string());
  }
  Parser parser(spec);
  bool blank = true;
  for (char c : spec) blank = blank && is_space(c);
  if (blank)
    throw ChannelSpecError(spec, 1, 1, "empty spec (use \"ideal\" for the default channel)");
  std::vector<StageText> texts = parser.split();
  if (texts.size() > kMaxSpecStages) {
    const StageText& extra = texts[kMaxSpecStages];
    parser.fail(extra.col, extra.len,
                "too many stages: " + std::to_string(texts.size()) + " written, at most " +
                    std::to_string(kMaxSpecStages));
  }

  std::vector<std::unique_ptr<Stage>> stages;
  bool has_reach = false;
  bool has_delay = false;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    StageText& st = texts[i];
    const StageEntry* f = find_stage(st.name);
    if (f == nullptr) {
      std::string known;
      for (const StageInfo& k : known_stages())
        known += (known.empty() ? "" : ", ") + std::string(k.name);
      parser.fail(st.col, st.len,
                  "unknown stage \"" + std::string(st.name) + "\" (known: " + known + ")");
    }
    StageArgs args(spec, st, defaults);
    std::unique_ptr<Stage> stage = f->make(args);
    args.finish();
    // A stage that asks the medium for collisions needs the final arrival time.
    if (stage->airtime() > core::Time{} && i + 1 != texts.size()) {
      parser.fail(
          st.col, st.len,
          std::string(st.name) + " must be the last stage (it needs the final arrival time)");
    }
    if (std::isfinite(stage->reach_m())) has_reach = true;
    if (st.name == "delay") has_delay = true;
    stages.push_back(std::move(stage));
  }
  if (!has_reach) stages.insert(stages.begin(), make_range_stage(defaults.range_m));
  if (!has_delay) {
    auto at = stages.end();
    if (stages.back()->airtime() > core::Time{}) --at;  // collisions stay last
    stages.insert(at, make_const_delay_stage(defaults.latency));
  }
  // At most kMaxSpecStages + 2 <= 255 stages: within what a Channel holds.
  return std::make_unique<Channel>(std::move(stages));
}

}  // namespace waggle::net
