#include "robots/comm_policy.h"

#include <algorithm>
#include <cmath>

#include "core/fmath.h"

namespace waggle::robots {

core::ParamCheck CommSettings::validate() const {
  if (auto e = core::check_probability("beta_send", beta_send)) return e;
  if (auto e = core::check_probability("beta_receive", beta_receive)) return e;
  return core::check_probability("min_tau", min_tau);
}

CommCounters& CommCounters::operator+=(const CommCounters& o) {
  for (const auto& f : kCommCounterFields) f.of(*this) += f.of(o);
  return *this;
}

CommPolicy::CommPolicy(const CommParams& params, const world::GridGeometry& grid, const Controller& controller)
    : params_(params), grid_(grid), controller_(&controller) {
  for (int b = 0; b < 256; ++b) {
    tau_of_byte_[static_cast<std::size_t>(b)] = decode_tau(static_cast<std::uint8_t>(b), params.tau_encoding);
  }
  inv_dist_.resize(static_cast<std::size_t>(grid.cells()));
  for (int i = 0; i < grid.cells(); ++i) {
    const world::CellXY c = grid.cell_of_index(i);
    const double d = core::fm::hypot(grid.center_x_m(c.x) - params.nest_x_m, grid.center_y_m(c.y) - params.nest_y_m);
    inv_dist_[static_cast<std::size_t>(i)] = 1.0 / std::max(d, 1e-9);
  }
}

Packet CommPolicy::describe(const BeliefGrid& belief, int i) const {
  const world::CellXY c = grid_.cell_of_index(i);
  Packet p;
  p.x = static_cast<std::uint8_t>(c.x);
  p.y = static_cast<std::uint8_t>(c.y);
  if (!params_.relay && belief.claimed(i)) {
    p.state = CellState::kUnknown;  // known only from a claim: not passed on
    return p;
  }
  p.state = belief.state(i);
  p.entity = belief.block(i);
  p.pheromone = encode_tau(belief.tau(i), params_.tau_encoding);
  return p;
}

Acceptance CommPolicy::accept(BeliefGrid& belief, const Packet& p) const {
  if (!grid_.contains(p.x, p.y)) return Acceptance::kMalformed;
  if (p.state == CellState::kHasBlock && p.entity == 0 && !params_.entity_zero_is_block) return Acceptance::kMalformed;
  if (!controller_->admits(*this, p)) return Acceptance::kFiltered;
  if (params_.accept_states == AcceptStates::kHasBlock && p.state != CellState::kHasBlock) return Acceptance::kState;
  const double tau_s = tau_of_byte_[p.pheromone];  // == decode_tau(), without a division per frame
  if (tau_s < params_.min_tau) return Acceptance::kMinTau;
  const int i = grid_.index(p.x, p.y);
  const double own = belief.tau(i);
  if (params_.stale_quantized ? p.pheromone <= encode_tau(own, params_.tau_encoding) : tau_s <= own) {
    return Acceptance::kStale;
  }
  // Only tenths decodes above 1 (bytes 11..255); a belief's tau stays in [0, 1].
  const double stored = params_.accept_tau == AcceptTau::kReset ? 1.0 : (tau_s < 1.0 ? tau_s : 1.0);
  if (p.state == CellState::kHasBlock && params_.claims == ClaimLanding::kStore) {
    belief.store_claim(i, p.entity, stored);
  } else {
    belief.set_claimed(i, p.state, p.state == CellState::kHasBlock ? p.entity : 0, stored);
  }
  return Acceptance::kIntegrated;
}

Acceptance CommPolicy::receive(BeliefGrid& belief, std::span<const std::uint8_t> bytes) const {
  const DecodeResult r = decode(bytes);
  if (!r.ok()) return Acceptance::kMalformed;
  return accept(belief, r.packet());
}

std::optional<net::Frame> CommPolicy::step(BeliefGrid& belief, std::span<const net::Received> inbox, core::Rng& rng,
                                           CommCounters& counters, std::vector<Acceptance>* verdicts) const {
  const double p_receive = rng.uniform01();
  counters.received += inbox.size();
  if (verdicts != nullptr) verdicts->clear();
  if (p_receive < params_.beta_receive) {
    // A copy of the frame just judged, while the belief is as it was when
    // that one was judged, gets its verdict without decoding or looking up
    // its cell again: a verdict is a function of the bytes and the belief
    // alone (an integrated frame changed the belief, so its next copy is
    // judged afresh). Only the previous frame is kept: a table of several
    // cost more than it saved (paired, 1.2 times as long under the files'
    // settings, no faster under text).
    const net::Frame* last = nullptr;
    std::uint64_t last_generation = 0;
    Acceptance last_verdict = Acceptance::kStale;
    for (const net::Received& r : inbox) {
      Acceptance a;
      if (last != nullptr && belief.generation() == last_generation && r.bytes == *last) {
        a = last_verdict;
      } else {
        last_generation = belief.generation();
        a = receive(belief, r.bytes);
        last = &r.bytes;
        last_verdict = a;
      }
      if (verdicts != nullptr) verdicts->push_back(a);
      switch (a) {
        case Acceptance::kIntegrated: ++counters.integrated; break;
        case Acceptance::kStale: ++counters.rejected_stale; break;
        case Acceptance::kMalformed: ++counters.rejected_malformed; break;
        case Acceptance::kMinTau: ++counters.rejected_min_tau; break;
        case Acceptance::kState: ++counters.rejected_state; break;
        case Acceptance::kFiltered: ++counters.rejected_filter; break;
      }
    }
  } else {
    counters.discarded_receive += inbox.size();
  }
  const double p_send = rng.uniform01();
  if (!(p_send < params_.beta_send)) return std::nullopt;
  const std::optional<int> cell = select(belief, rng);
  if (!cell) {
    ++counters.nothing_to_send;
    return std::nullopt;
  }
  return encode(describe(belief, *cell));
}

}  // namespace waggle::robots
