// gilbert: Gilbert-Elliott burst loss per link.

#include "net/stages/stage_kit.h"

namespace waggle::net {
namespace {

class GilbertStage final : public RandomStage {
 public:
  GilbertStage(double p, double r, double h, double k) : p_(p), r_(r), h_(h), k_(k) {}
  std::string_view name() const override { return "gilbert"; }
  std::string describe() const override {
    return "gilbert(" + core::format_number(p_) + ", " + core::format_number(r_) + ", " + core::format_number(h_) +
           ", " + core::format_number(k_) + ")";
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

std::unique_ptr<Stage> make_gilbert(StageArgs& a) {
  if (a.has("loss") || a.has("burst")) {
    if (a.has("p") || a.has("r") || a.has("h") || a.has("k")) {
      a.fail(a.text().col, a.text().len,
             "gilbert: give either (p, r, h, k) or (loss, burst), not both");
    }
    const double loss =
        a.real(99, "loss", std::nullopt, {0.0, 1.0, true, true}, "", "mean loss in (0, 1)");
    const double burst = a.real(99, "burst", std::nullopt, {1.0, kInf, false, true}, "",
                                "mean burst length >= 1 packet");
    for (const StageArg& x : a.text().args) {
      if (x.key.empty()) a.fail(x.col, x.len, "gilbert: positional parameter with loss/burst");
    }
    const double r = 1.0 / burst;
    const double p = loss * r / (1.0 - loss);
    if (p > 1.0) {
      a.fail_stage("gilbert: loss " + core::format_number(loss) + " with burst " + core::format_number(burst) +
                   " needs P(good->bad) = " + core::format_number(p) + " > 1; raise the burst length");
    }
    if (!(p > 0.0)) {  // loss * r underflowed: a chain that never turns bad
      a.fail_stage("gilbert: loss " + core::format_number(loss) + " with burst " + core::format_number(burst) +
                   " gives P(good->bad) = 0; raise the loss or lower the burst length");
    }
    a.finish();
    return std::make_unique<GilbertStage>(p, r, 0.0, 1.0);
  }
  const double p =
      a.real(0, "p", std::nullopt, {0.0, 1.0, true, false}, "", "P(good->bad) in (0, 1]");
  const double r =
      a.real(1, "r", std::nullopt, {0.0, 1.0, true, false}, "", "P(bad->good) in (0, 1]");
  const double h = a.prob(2, "h", 0.0);
  const double k = a.prob(3, "k", 1.0);
  return std::make_unique<GilbertStage>(p, r, h, k);
}

}  // namespace

extern const StageEntry kStage_gilbert{
    "gilbert",
    "gilbert(p, r, h=0, k=1) or gilbert(loss=L, burst=B): Gilbert-Elliott burst loss per link",
    "gilbert(loss=0.3, burst=5)", make_gilbert};

}  // namespace waggle::net
