#include "net/channel.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

namespace waggle::net {

// ---------------------------------------------------------------------------
// Errors

namespace {

std::string format_spec_error(std::string_view spec, std::size_t column, std::size_t length,
                              const std::string& message) {
  std::string out = "bad channel spec: " + message + " at column " + std::to_string(column);
  out += "\n  ";
  out += spec;
  out += "\n  ";
  out += std::string(column - 1, ' ');
  out += std::string(length, '^');
  return out;
}

}  // namespace

ChannelSpecError::ChannelSpecError(std::string_view spec, std::size_t column, std::size_t length,
                                   const std::string& message)
    : std::invalid_argument(format_spec_error(spec, std::max<std::size_t>(column, 1),
                                              std::max<std::size_t>(length, 1), message)),
      spec_(spec),
      column_(std::max<std::size_t>(column, 1)),
      length_(std::max<std::size_t>(length, 1)),
      message_(message) {}

// ---------------------------------------------------------------------------
// Stage defaults

double Stage::reach_m() const { return std::numeric_limits<double>::infinity(); }
void Stage::add_link(std::size_t /*link*/, core::Rng /*rng*/) {}

namespace {

// Shortest text that parses back to the same double.
std::string fmt_num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string fmt_time(core::Time t) { return t.to_string(); }

// latency + d, saturating at kMaxLatency (and never overflowing, whatever a
// stage put in `latency`). REQUIRES: d >= 0.
core::Time add_latency(core::Time latency, core::Time d) {
  std::int64_t sum = 0;
  if (__builtin_add_overflow(latency.count_ns(), d.count_ns(), &sum) ||
      sum > kMaxLatency.count_ns()) {
    return kMaxLatency;
  }
  return core::Time::ns(sum);
}

// A drawn delay in nanoseconds as a time in [0, kMaxLatency]: the tail beyond
// the maximum (and a NaN, which no draw should give) is cut at the maximum.
core::Time drawn_delay(double ns) {
  constexpr auto kMax_ns = static_cast<double>(kMaxLatency.count_ns());
  if (!(ns < kMax_ns)) return kMaxLatency;
  if (!(ns > 0.0)) return core::Time{};
  return core::Time::ns(std::llround(ns));
}

inline void drop(Verdict& v, std::uint8_t self) {
  if (v.delivered) {
    v.delivered = false;
    v.cause = self;
  }
}

// ---------------------------------------------------------------------------
// Stages

class RangeStage final : public Stage {
 public:
  explicit RangeStage(double r_m) : r_m_(r_m), r_sq_(r_m * r_m) {}
  std::string_view name() const override { return "range"; }
  std::string describe() const override { return "range(" + fmt_num(r_m_) + ")"; }
  double reach_m() const override { return r_m_; }
  bool fixed() const override { return true; }
  void apply(const LinkInput& in, std::size_t, std::uint8_t self, Verdict& v) override {
    // ARGoS: received when distance < r; exactly r is out.
    if (!(in.distance_sq_m2 < r_sq_)) drop(v, self);
  }

 private:
  double r_m_;
  double r_sq_;
};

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

class BernoulliStage final : public RandomStage {
 public:
  explicit BernoulliStage(double p) : p_(p) {}
  std::string_view name() const override { return "bernoulli"; }
  std::string describe() const override { return "bernoulli(" + fmt_num(p_) + ")"; }
  void apply(const LinkInput&, std::size_t link, std::uint8_t self, Verdict& v) override {
    if (rngs_[link].uniform01() < p_) drop(v, self);
  }

 private:
  double p_;
};

class GilbertStage final : public RandomStage {
 public:
  GilbertStage(double p, double r, double h, double k) : p_(p), r_(r), h_(h), k_(k) {}
  std::string_view name() const override { return "gilbert"; }
  std::string describe() const override {
    return "gilbert(" + fmt_num(p_) + ", " + fmt_num(r_) + ", " + fmt_num(h_) + ", " + fmt_num(k_) +
           ")";
  }
  void add_link(std::size_t link, core::Rng rng) override {
    // The first draw of the link's stream sets its state from the stationary law.
    const bool bad = rng.uniform01() < p_ / (p_ + r_);
    RandomStage::add_link(link, rng);
    if (bad_.size() <= link) bad_.resize(link + 1, 0);
    bad_[link] = bad ? 1 : 0;
  }
  void apply(const LinkInput&, std::size_t link, std::uint8_t self, Verdict& v) override {
    core::Rng& rng = rngs_[link];
    const double step = rng.uniform01();
    const double rx = rng.uniform01();
    bool bad = bad_[link] != 0;
    bad = bad ? !(step < r_) : (step < p_);
    bad_[link] = bad ? 1 : 0;
    if (!(rx < (bad ? h_ : k_))) drop(v, self);
  }

 private:
  double p_, r_, h_, k_;
  std::vector<std::uint8_t> bad_;
};

// Phi^-1(1e-6): where the default logdistance cut-off sits.
constexpr double kLogDistanceCutoffZ = 4.753424308822899;

class LogDistanceStage final : public RandomStage {
 public:
  LogDistanceStage(double d50_m, double exponent, double sigma_db, double max_m)
      : d50_m_(d50_m), n_(exponent), sigma_db_(sigma_db), max_m_(max_m), max_sq_(max_m * max_m) {}
  static double default_max_m(double d50_m, double exponent, double sigma_db) {
    return d50_m * std::pow(10.0, kLogDistanceCutoffZ * sigma_db / (10.0 * exponent));
  }
  std::string_view name() const override { return "logdistance"; }
  std::string describe() const override {
    return "logdistance(" + fmt_num(d50_m_) + ", " + fmt_num(n_) + ", " + fmt_num(sigma_db_) +
           ", " + fmt_num(max_m_) + ")";
  }
  double reach_m() const override { return max_m_; }
  bool stateful() const override { return sigma_db_ > 0.0; }
  void apply(const LinkInput& in, std::size_t link, std::uint8_t self, Verdict& v) override {
    const double shadow_db = sigma_db_ > 0.0 ? rngs_[link].normal(0.0, sigma_db_) : 0.0;
    if (!(in.distance_sq_m2 < max_sq_)) {
      drop(v, self);
      return;
    }
    // Margin of the mean received power over the threshold, in dB:
    // 10 n log10(d50 / d) = 5 n log10(d50^2 / d^2).
    const double margin_db = 5.0 * n_ * std::log10(d50_m_ * d50_m_ / in.distance_sq_m2);
    if (!(shadow_db < margin_db)) drop(v, self);
  }

 private:
  double d50_m_, n_, sigma_db_, max_m_, max_sq_;
};

class CorruptStage final : public RandomStage {
 public:
  CorruptStage(double p, int bits) : p_(p), bits_(bits) {}
  std::string_view name() const override { return "corrupt"; }
  std::string describe() const override {
    return "corrupt(" + fmt_num(p_) + ", " + std::to_string(bits_) + ")";
  }
  void apply(const LinkInput&, std::size_t link, std::uint8_t, Verdict& v) override {
    core::Rng& rng = rngs_[link];
    if (!(rng.uniform01() < p_)) return;
    // `bits_` distinct positions of 48: a partial Fisher-Yates shuffle.
    constexpr int kBits = static_cast<int>(kPacketSize) * 8;
    std::uint8_t order[kBits];
    for (int i = 0; i < kBits; ++i) order[i] = static_cast<std::uint8_t>(i);
    for (int i = 0; i < bits_; ++i) {
      const int j = i + static_cast<int>(rng.below(static_cast<std::uint64_t>(kBits - i)));
      std::swap(order[i], order[j]);
      const int bit = order[i];
      v.bytes[static_cast<std::size_t>(bit / 8)] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    }
    v.corrupted = true;
  }

 private:
  double p_;
  int bits_;
};

class DuplicateStage final : public RandomStage {
 public:
  DuplicateStage(double p, core::Time extra) : p_(p), extra_(extra) {}
  std::string_view name() const override { return "duplicate"; }
  std::string describe() const override {
    return "duplicate(" + fmt_num(p_) + ", " + fmt_time(extra_) + ")";
  }
  void apply(const LinkInput&, std::size_t link, std::uint8_t, Verdict& v) override {
    if (rngs_[link].uniform01() < p_) {
      v.duplicated = true;
      v.duplicate_extra = extra_;
    }
  }

 private:
  double p_;
  core::Time extra_;
};

enum class DelayKind { kConst, kUniform, kNormal, kExp };

class DelayStage final : public RandomStage {
 public:
  DelayStage(DelayKind kind, core::Time a, core::Time b) : kind_(kind), a_(a), b_(b) {}
  std::string_view name() const override { return "delay"; }
  std::string describe() const override {
    switch (kind_) {
      case DelayKind::kConst:
        return "delay(const, " + fmt_time(a_) + ")";
      case DelayKind::kUniform:
        return "delay(uniform, " + fmt_time(a_) + ", " + fmt_time(b_) + ")";
      case DelayKind::kNormal:
        return "delay(normal, " + fmt_time(a_) + ", " + fmt_time(b_) + ")";
      case DelayKind::kExp:
        return "delay(exp, " + fmt_time(a_) + ")";
    }
    return "delay()";
  }
  bool stateful() const override { return kind_ != DelayKind::kConst; }
  bool fixed() const override { return kind_ == DelayKind::kConst; }
  core::Time fixed_latency() const override {
    return kind_ == DelayKind::kConst ? a_ : core::Time{};
  }
  void apply(const LinkInput&, std::size_t link, std::uint8_t, Verdict& v) override {
    const auto a = static_cast<double>(a_.count_ns());
    const auto b = static_cast<double>(b_.count_ns());
    switch (kind_) {
      case DelayKind::kConst:
        v.latency = add_latency(v.latency, a_);
        return;
      case DelayKind::kUniform: {
        // Uniform on [lo, hi) in whole nanoseconds (lo, hi <= kMaxLatency).
        const double span = b - a;
        v.latency = add_latency(
            v.latency, core::Time::ns(a_.count_ns() + static_cast<std::int64_t>(std::floor(
                                                          span * rngs_[link].uniform01()))));
        return;
      }
      case DelayKind::kNormal: {
        const double x =
            rngs_[link].truncated_normal(a, b, 0.0, std::numeric_limits<double>::max());
        v.latency = add_latency(v.latency, drawn_delay(x));
        return;
      }
      case DelayKind::kExp:
        v.latency = add_latency(v.latency, drawn_delay(rngs_[link].exponential(a)));
        return;
    }
  }

 private:
  DelayKind kind_;
  core::Time a_;
  core::Time b_;
};

class CollideStage final : public Stage {
 public:
  explicit CollideStage(core::Time airtime) : airtime_(airtime) {}
  std::string_view name() const override { return "collide"; }
  std::string describe() const override { return "collide(" + fmt_time(airtime_) + ")"; }
  void apply(const LinkInput&, std::size_t, std::uint8_t, Verdict& v) override {
    v.airtime = airtime_;
  }
  core::Time airtime() const { return airtime_; }

 private:
  core::Time airtime_;
};

// Blocked when the segment S -> R passes through another node's disc: the
// disc's centre P lies at distance < radius from the segment, with its
// closest point strictly between S and R (0 < t < 1 for S + t (R - S)).
// Without a division: t L^2 = (P - S) . (R - S) and distance^2 L^2 =
// ((P - S) x (R - S))^2, with L^2 = |R - S|^2. Such a P has
// |P - S|^2 = t^2 L^2 + distance^2 < L^2 + radius^2.
class OccludeStage final : public Stage {
 public:
  std::string_view name() const override { return "occlude"; }
  std::string describe() const override { return "occlude"; }
  bool uses_layout() const override { return true; }
  void apply(const LinkInput& in, std::size_t, std::uint8_t self, Verdict& v) override {
    // Draws nothing: a link already dropped needs no geometry.
    if (!v.delivered || in.layout == nullptr) return;
    const NodeLayout& layout = *in.layout;
    if (!(layout.max_radius_m() > 0.0)) return;
    gather(layout, in.sender);
    const Body r = layout.body(in.receiver);
    const double dx = r.x_m - sx_;
    const double dy = r.y_m - sy_;
    const double len_sq = dx * dx + dy * dy;
    if (!(len_sq > 0.0)) return;  // no segment between two nodes at one point
    const double limit = len_sq + max_r2_;
    for (const Near& b : near_) {
      if (!(b.d2 < limit)) break;  // sorted by distance: no farther body can block
      const double along = b.px * dx + b.py * dy;  // t L^2
      if (!(along > 0.0 && along < len_sq) || b.id == in.receiver) continue;
      const double cross = b.px * dy - b.py * dx;  // distance L
      if (cross * cross < b.r2 * len_sq) {
        drop(v, self);
        return;
      }
    }
  }

 private:
  struct Near {  // a possible blocker, relative to the sender
    double d2;   // squared distance from the sender
    double px, py;
    double r2;
    NodeId id;
  };

  // The bodies near `sender` (all but the sender within reach + max radius),
  // nearest first; kept while the sender and the layout stay the same (the
  // links of one broadcast).
  void gather(const NodeLayout& layout, NodeId sender) {
    if (&layout == layout_ && layout.version() == version_ && sender == sender_) return;
    layout_ = &layout;
    version_ = layout.version();
    sender_ = sender;
    const Body s = layout.body(sender);
    sx_ = s.x_m;
    sy_ = s.y_m;
    const double max_r = layout.max_radius_m();
    max_r2_ = max_r * max_r;
    const double w = layout.reach_m() + max_r;
    layout.bodies_in_box(sx_ - w, sy_ - w, sx_ + w, sy_ + w, bodies_);
    near_.clear();
    for (const Body& b : bodies_) {
      if (b.id == sender) continue;
      const double px = b.x_m - sx_;
      const double py = b.y_m - sy_;
      near_.push_back(Near{px * px + py * py, px, py, b.radius_m * b.radius_m, b.id});
    }
    std::sort(near_.begin(), near_.end(), [](const Near& a, const Near& b) {
      return a.d2 < b.d2 || (a.d2 == b.d2 && a.id < b.id);
    });
  }

  // Reused buffers: no allocation once warmed up.
  std::vector<Body> bodies_;
  std::vector<Near> near_;
  const NodeLayout* layout_ = nullptr;
  std::uint64_t version_ = 0;
  NodeId sender_ = 0;
  double sx_ = 0.0, sy_ = 0.0, max_r2_ = 0.0;
};

}  // namespace

// ---------------------------------------------------------------------------
// Link table: (sender, receiver) -> dense index, open addressing, linear probing.

struct Channel::LinkTable {
  static constexpr std::uint64_t kEmpty = UINT64_MAX;
  std::vector<std::uint64_t> keys;
  std::vector<std::uint32_t> values;
  std::size_t count = 0;
  std::size_t mask = 0;

  LinkTable() { rehash(64); }

  void rehash(std::size_t capacity) {
    std::vector<std::uint64_t> old_keys = std::move(keys);
    std::vector<std::uint32_t> old_values = std::move(values);
    keys.assign(capacity, kEmpty);
    values.assign(capacity, 0);
    mask = capacity - 1;
    for (std::size_t i = 0; i < old_keys.size(); ++i) {
      if (old_keys[i] != kEmpty) place(old_keys[i], old_values[i]);
    }
  }
  void place(std::uint64_t key, std::uint32_t value) {
    std::size_t i = core::mix64(key) & mask;
    while (keys[i] != kEmpty) i = (i + 1) & mask;
    keys[i] = key;
    values[i] = value;
  }
  // Returns (index, inserted).
  std::pair<std::uint32_t, bool> find_or_add(std::uint64_t key) {
    std::size_t i = core::mix64(key) & mask;
    while (keys[i] != kEmpty) {
      if (keys[i] == key) return {values[i], false};
      i = (i + 1) & mask;
    }
    const auto index = static_cast<std::uint32_t>(count++);
    keys[i] = key;
    values[i] = index;
    if (2 * count > keys.size()) rehash(2 * keys.size());
    return {index, true};
  }
  void clear() {
    std::fill(keys.begin(), keys.end(), kEmpty);
    count = 0;
  }
};

Channel::Channel(std::vector<std::unique_ptr<Stage>> stages)
    : stages_(std::move(stages)), links_(std::make_unique<LinkTable>()) {
  if (stages_.empty() || stages_.size() > 255) {
    throw std::invalid_argument("a channel needs 1 to 255 stages, got " +
                                std::to_string(stages_.size()));
  }
  reach_m_ = std::numeric_limits<double>::infinity();
  deterministic_ = true;
  std::vector<std::pair<std::string, int>> seen;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    Stage& s = *stages_[i];
    reach_m_ = std::min(reach_m_, s.reach_m());
    if (s.fixed()) {
      constant_latency_ = add_latency(constant_latency_, s.fixed_latency());
    } else {
      deterministic_ = false;
    }
    if (auto* c = dynamic_cast<CollideStage*>(&s); c != nullptr) airtime_ = c->airtime();
    uses_layout_ = uses_layout_ || s.uses_layout();
    if (s.stateful()) {
      int k = 0;
      for (auto& [name, n] : seen) {
        if (name == s.name()) k = ++n;
      }
      if (k == 0) seen.emplace_back(std::string(s.name()), 0);
      stateful_stages_.push_back(&s);
      stateful_index_.push_back(static_cast<std::uint8_t>(i));
      stream_names_.push_back("net.channel." + std::string(s.name()) + "." + std::to_string(k));
    }
  }
}

Channel::~Channel() = default;

void Channel::reset(std::uint64_t run_seed) {
  run_seed_ = run_seed;
  links_->clear();
}

std::size_t Channel::link_count() const { return links_->count; }

void Channel::evaluate(const LinkInput& in, Verdict& v) {
  std::size_t link = 0;
  if (!stateful_stages_.empty()) {
    const std::uint64_t key = (static_cast<std::uint64_t>(in.sender) << 32) | in.receiver;
    const auto [index, inserted] = links_->find_or_add(key);
    link = index;
    if (inserted) {
      for (std::size_t j = 0; j < stateful_stages_.size(); ++j) {
        stateful_stages_[j]->add_link(
            link, core::Rng(run_seed_, stream_names_[j], in.sender, in.receiver));
      }
    }
  }
  const std::size_t n = stages_.size();
  for (std::size_t i = 0; i < n; ++i) stages_[i]->apply(in, link, static_cast<std::uint8_t>(i), v);
}

std::string Channel::describe() const {
  std::string out;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    if (i > 0) out += " | ";
    out += stages_[i]->describe();
  }
  return out;
}

// ---------------------------------------------------------------------------
// Parser

namespace {

struct Arg {
  std::string_view key;  // empty for a positional argument
  std::string_view value;
  std::size_t col = 0;  // 1-based column of the argument (key or value)
  std::size_t len = 0;
  std::size_t value_col = 0;
  bool used = false;
};

struct StageText {
  std::string_view name;
  std::size_t col = 0;
  std::size_t len = 0;
  std::vector<Arg> args;
  std::size_t close_col = 0;  // column of ')' (or end of the name if none)
};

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
        Arg arg;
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

// Typed access to one stage's arguments, by position or by name.
class Args {
 public:
  Args(const Parser& p, StageText& st) : p_(p), st_(st) {}

  // The argument at `pos` (if positional) or named `key`; nullptr if absent.
  Arg* find(std::size_t pos, std::string_view key) {
    Arg* named = nullptr;
    std::size_t positional = 0;
    for (Arg& a : st_.args) {
      if (a.key.empty()) {
        if (positional == pos) named = &a;
        ++positional;
      }
    }
    for (Arg& a : st_.args) {
      if (a.key == key) {
        if (named != nullptr && named->key.empty()) {
          p_.fail(a.col, a.len, "parameter \"" + std::string(key) + "\" given twice");
        }
        if (named != nullptr)
          p_.fail(a.col, a.len, "parameter \"" + std::string(key) + "\" given twice");
        named = &a;
      }
    }
    if (named != nullptr) named->used = true;
    return named;
  }
  bool has(std::string_view key) {
    for (Arg& a : st_.args) {
      if (a.key == key) return true;
    }
    return false;
  }

  [[noreturn]] void missing(std::string_view key, std::string_view what) const {
    p_.fail(st_.close_col, 1,
            std::string(st_.name) + ": missing parameter \"" + std::string(key) + "\" (" +
                std::string(what) + ")");
  }
  [[noreturn]] void bad(const Arg& a, const std::string& msg) const {
    p_.fail(a.value_col, a.value.size(), std::string(st_.name) + ": " + msg);
  }

  // A plain number with an optional unit suffix; returns (number, suffix).
  std::pair<double, std::string_view> number(const Arg& a, std::string_view key) const {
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

  double real(std::size_t pos, std::string_view key, std::optional<double> dflt, double lo,
              double hi, bool lo_open, bool hi_open, std::string_view unit, std::string_view what) {
    Arg* a = find(pos, key);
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
    const bool below = lo_open ? !(v > lo) : !(v >= lo);
    const bool above = hi_open ? !(v < hi) : !(v <= hi);
    if (below || above) {
      bad(*a, "parameter \"" + std::string(key) + "\" = " + std::string(a->value) +
                  " is out of range " + (lo_open ? "(" : "[") + fmt_num(lo) + ", " +
                  (std::isinf(hi) ? std::string("inf") : fmt_num(hi)) + (hi_open ? ")" : "]"));
    }
    return v;
  }
  double prob(std::size_t pos, std::string_view key, std::optional<double> dflt = std::nullopt) {
    return real(pos, key, dflt, 0.0, 1.0, false, false, "", "a probability in [0, 1]");
  }

  core::Time time(std::size_t pos, std::string_view key, std::optional<core::Time> dflt,
                  bool positive) {
    Arg* a = find(pos, key);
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

  int integer(std::size_t pos, std::string_view key, std::optional<int> dflt, int lo, int hi) {
    Arg* a = find(pos, key);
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

  std::string_view word(std::size_t pos, std::string_view key, std::string_view what) {
    Arg* a = find(pos, key);
    if (a == nullptr) missing(key, what);
    return a->value;
  }
  Arg& arg_of(std::size_t pos, std::string_view key) {
    Arg* a = find(pos, key);
    return *a;
  }

  // Every argument must have been used.
  void finish() const {
    for (const Arg& a : st_.args) {
      if (!a.used) {
        if (!a.key.empty()) {
          p_.fail(a.col, a.len,
                  std::string(st_.name) + ": unknown parameter \"" + std::string(a.key) + "\"");
        }
        p_.fail(a.col, a.len, std::string(st_.name) + ": too many parameters");
      }
    }
  }

  const StageText& text() const { return st_; }
  const Parser& parser() const { return p_; }

 private:
  const Parser& p_;
  StageText& st_;
};

constexpr double kInf = std::numeric_limits<double>::infinity();

using Factory = std::unique_ptr<Stage> (*)(Args&);

std::unique_ptr<Stage> make_range(Args& a) {
  return std::make_unique<RangeStage>(
      a.real(0, "r", std::nullopt, 0.0, kInf, true, true, "m", "range in m"));
}

std::unique_ptr<Stage> make_bernoulli(Args& a) {
  return std::make_unique<BernoulliStage>(a.prob(0, "p"));
}

std::unique_ptr<Stage> make_gilbert(Args& a) {
  if (a.has("loss") || a.has("burst")) {
    if (a.has("p") || a.has("r") || a.has("h") || a.has("k")) {
      a.parser().fail(a.text().col, a.text().len,
                      "gilbert: give either (p, r, h, k) or (loss, burst), not both");
    }
    const double loss =
        a.real(99, "loss", std::nullopt, 0.0, 1.0, true, true, "", "mean loss in (0, 1)");
    const double burst = a.real(99, "burst", std::nullopt, 1.0, kInf, false, true, "",
                                "mean burst length >= 1 packet");
    for (const Arg& x : a.text().args) {
      if (x.key.empty())
        a.parser().fail(x.col, x.len, "gilbert: positional parameter with loss/burst");
    }
    const double r = 1.0 / burst;
    const double p = loss * r / (1.0 - loss);
    if (p > 1.0) {
      a.parser().fail(a.text().col, a.text().close_col - a.text().col + 1,
                      "gilbert: loss " + fmt_num(loss) + " with burst " + fmt_num(burst) +
                          " needs P(good->bad) = " + fmt_num(p) + " > 1; raise the burst length");
    }
    if (!(p > 0.0)) {  // loss * r underflowed: a chain that never turns bad
      a.parser().fail(a.text().col, a.text().close_col - a.text().col + 1,
                      "gilbert: loss " + fmt_num(loss) + " with burst " + fmt_num(burst) +
                          " gives P(good->bad) = 0; raise the loss or lower the burst length");
    }
    a.finish();
    return std::make_unique<GilbertStage>(p, r, 0.0, 1.0);
  }
  const double p =
      a.real(0, "p", std::nullopt, 0.0, 1.0, true, false, "", "P(good->bad) in (0, 1]");
  const double r =
      a.real(1, "r", std::nullopt, 0.0, 1.0, true, false, "", "P(bad->good) in (0, 1]");
  const double h = a.prob(2, "h", 0.0);
  const double k = a.prob(3, "k", 1.0);
  return std::make_unique<GilbertStage>(p, r, h, k);
}

std::unique_ptr<Stage> make_logdistance(Args& a) {
  const double d50 =
      a.real(0, "d50", std::nullopt, 0.0, kInf, true, true, "m", "median range in m");
  const double n = a.real(1, "n", 3.0, 0.0, kInf, true, true, "", "path-loss exponent");
  const double sigma = a.real(2, "sigma", 4.0, 0.0, kInf, false, true, "dB", "shadowing in dB");
  const double max = a.real(3, "max", LogDistanceStage::default_max_m(d50, n, sigma), 0.0, kInf,
                            true, true, "m", "cut-off in m");
  if (!std::isfinite(max)) {  // only the default can be: a given max must be finite
    a.parser().fail(a.text().col, a.text().close_col - a.text().col + 1,
                    "logdistance: sigma / n is too large for a finite default cut-off; give max");
  }
  return std::make_unique<LogDistanceStage>(d50, n, sigma, max);
}

std::unique_ptr<Stage> make_corrupt(Args& a) {
  const double p = a.prob(0, "p");
  const int bits = a.integer(1, "bits", 1, 1, static_cast<int>(kPacketSize) * 8);
  return std::make_unique<CorruptStage>(p, bits);
}

std::unique_ptr<Stage> make_duplicate(Args& a) {
  const double p = a.prob(0, "p");
  const core::Time extra = a.time(1, "extra", core::Time::ms(1), false);
  return std::make_unique<DuplicateStage>(p, extra);
}

std::unique_ptr<Stage> make_delay(Args& a) {
  const std::string_view kind = a.word(0, "kind", "const, uniform, normal or exp");
  if (kind == "const") {
    return std::make_unique<DelayStage>(DelayKind::kConst, a.time(1, "d", std::nullopt, false),
                                        core::Time{});
  }
  if (kind == "uniform") {
    const core::Time lo = a.time(1, "lo", std::nullopt, false);
    const core::Time hi = a.time(2, "hi", std::nullopt, false);
    if (hi < lo) {
      Arg& h = a.arg_of(2, "hi");
      a.bad(h, "hi (" + hi.to_string() + ") must be >= lo (" + lo.to_string() + ")");
    }
    return std::make_unique<DelayStage>(DelayKind::kUniform, lo, hi);
  }
  if (kind == "normal") {
    const core::Time mean = a.time(1, "mean", std::nullopt, false);
    const core::Time sd = a.time(2, "sd", std::nullopt, false);
    return std::make_unique<DelayStage>(DelayKind::kNormal, mean, sd);
  }
  if (kind == "exp") {
    return std::make_unique<DelayStage>(DelayKind::kExp, a.time(1, "mean", std::nullopt, true),
                                        core::Time{});
  }
  Arg& k = a.arg_of(0, "kind");
  a.bad(k, "unknown kind \"" + std::string(kind) + "\" (expected const, uniform, normal or exp)");
}

std::unique_ptr<Stage> make_occlude(Args&) { return std::make_unique<OccludeStage>(); }

std::unique_ptr<Stage> make_collide(Args& a) {
  return std::make_unique<CollideStage>(a.time(0, "airtime", std::nullopt, true));
}

struct FactoryEntry {
  std::string_view name;
  Factory make;
};

constexpr FactoryEntry kFactories[] = {
    {"range", make_range},     {"bernoulli", make_bernoulli}, {"logdistance", make_logdistance},
    {"gilbert", make_gilbert}, {"corrupt", make_corrupt},     {"duplicate", make_duplicate},
    {"delay", make_delay},     {"occlude", make_occlude},     {"collide", make_collide},
};

}  // namespace

const std::vector<StageInfo>& known_stages() {
  static const std::vector<StageInfo> kInfo = {
      {"ideal", "unit disk of the default range (2 m); default latency one tick"},
      {"range", "range(r): lost unless distance < r (m)"},
      {"bernoulli", "bernoulli(p): independent loss with probability p"},
      {"logdistance",
       "logdistance(d50, n=3, sigma=4dB, max): log-distance path loss, log-normal shadowing"},
      {"gilbert",
       "gilbert(p, r, h=0, k=1) or gilbert(loss=L, burst=B): Gilbert-Elliott burst loss per link"},
      {"corrupt", "corrupt(p, bits=1): with probability p flip exactly `bits` bits"},
      {"duplicate", "duplicate(p, extra=1ms): with probability p a second copy, `extra` later"},
      {"delay",
       "delay(const, d) | delay(uniform, lo, hi) | delay(normal, mean, sd) | delay(exp, mean)"},
      {"occlude",
       "occlude: lost when another node's body blocks the line (not applied by channel sample)"},
      {"collide", "collide(airtime): ALOHA collisions at each receiver (last stage)"},
  };
  return kInfo;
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
    if (st.name == "ideal") {
      if (!st.args.empty())
        parser.fail(st.args[0].col, st.args[0].len, "ideal takes no parameters");
      stages.push_back(std::make_unique<RangeStage>(defaults.range_m));
      has_reach = true;
      continue;
    }
    const FactoryEntry* f = nullptr;
    for (const FactoryEntry& e : kFactories) {
      if (e.name == st.name) f = &e;
    }
    if (f == nullptr) {
      std::string known;
      for (const StageInfo& k : known_stages())
        known += (known.empty() ? "" : ", ") + std::string(k.name);
      parser.fail(st.col, st.len,
                  "unknown stage \"" + std::string(st.name) + "\" (known: " + known + ")");
    }
    if (st.name == "collide" && i + 1 != texts.size()) {
      parser.fail(st.col, st.len,
                  "collide must be the last stage (it needs the final arrival time)");
    }
    Args args(parser, st);
    std::unique_ptr<Stage> stage = f->make(args);
    args.finish();
    if (std::isfinite(stage->reach_m())) has_reach = true;
    if (st.name == "delay") has_delay = true;
    stages.push_back(std::move(stage));
  }
  if (!has_reach) stages.insert(stages.begin(), std::make_unique<RangeStage>(defaults.range_m));
  if (!has_delay) {
    auto at = stages.end();
    if (dynamic_cast<CollideStage*>(stages.back().get()) != nullptr) --at;
    stages.insert(at,
                  std::make_unique<DelayStage>(DelayKind::kConst, defaults.latency, core::Time{}));
  }
  // At most kMaxSpecStages + 2 <= 255 stages: within what a Channel holds.
  return std::make_unique<Channel>(std::move(stages));
}

}  // namespace waggle::net
