#include "robots/belief_grid.h"

#include <algorithm>
#include <cmath>

#include "core/fmath.h"

namespace waggle::robots {

DecayTable::DecayTable(double rho, double forget_below) : rho_(rho), forget_below_(forget_below) {
  const double f = 1.0 - rho;
  // Enough entries to cover the forgetting horizon of tau = 1 (9,206 steps at
  // rho = 0.001), capped so a tiny rho does not build a huge table.
  constexpr std::size_t kCap = std::size_t{1} << 20;
  table_.reserve(1024);
  double v = 1.0;
  table_.push_back(v);
  if (f < 1.0) {
    while (table_.size() < kCap) {
      v *= f;
      table_.push_back(v);
      if (v < forget_below_ || v == 0.0) break;
    }
  }
  forget_age_one_ = -1;
  forget_age_one_ = forget_age(1.0);
}

double DecayTable::slow_factor(std::int64_t age) const {
  if (rho_ == 0.0) return 1.0;
  // Continue from the last table entry by powers; only reached past the table.
  const auto last = static_cast<std::int64_t>(table_.size()) - 1;
  return table_.back() * core::fm::pow(1.0 - rho_, static_cast<double>(age - last));
}

std::int64_t DecayTable::forget_age(double tau0) const {
  // forget_below 0: nothing is ever forgotten (no tau > 0 lies below it).
  if (!(forget_below_ > 0.0)) return kNever;
  // 1 - rho == 1 in double arithmetic: tau never decays.
  if (!(tau0 > 0.0) || rho_ == 0.0 || 1.0 - rho_ == 1.0) return tau0 > 0.0 && tau0 < forget_below_ ? 0 : kNever;
  if (tau0 == 1.0 && forget_age_one_ >= 0) return forget_age_one_;
  if (tau0 < forget_below_) return 0;
  // Binary search for the first k with tau0 * table[k] < forget_below.
  std::int64_t lo = 0, hi = static_cast<std::int64_t>(table_.size()) - 1;
  if (tau0 * table_[static_cast<std::size_t>(hi)] >= forget_below_) {
    // Beyond the table: step on with factor() (rare; only for tiny rho).
    const double steps = std::ceil(core::fm::log(forget_below_ / tau0) / core::fm::log(1.0 - rho_));
    // Past 2^62 steps (no run is that long) the cell is never forgotten.
    if (!(steps < 0x1p62)) return kNever;
    std::int64_t k = static_cast<std::int64_t>(steps);
    if (k < hi) k = hi;
    while (tau0 * factor(k) >= forget_below_) ++k;
    while (k > 0 && tau0 * factor(k - 1) < forget_below_) --k;
    return k;
  }
  while (lo < hi) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    if (tau0 * table_[static_cast<std::size_t>(mid)] < forget_below_) hi = mid;
    else lo = mid + 1;
  }
  return lo;
}

BeliefGrid::BeliefGrid(const world::GridGeometry& grid, const DecayTable& decay, EmptyTau empty_tau)
    : grid_(grid),
      decay_(&decay),
      empty_tau_(empty_tau),
      width_(static_cast<unsigned>(grid.width())),
      row_magic_((std::uint64_t{1} << 40) / static_cast<std::uint64_t>(grid.width()) + 1),
      tiles_per_row_(static_cast<std::size_t>((grid.width() + kTileSide - 1) / kTileSide)) {
  const auto tile_rows = static_cast<std::size_t>((grid.height() + kTileSide - 1) / kTileSide);
  tile_of_.assign(tiles_per_row_ * tile_rows, kNoTile);
  block_cell_.assign(256, -1);
  has_block_.reserve(64);
}

BeliefGrid::Tile& BeliefGrid::make_tile(int i) {
  std::uint32_t& t = tile_of_[tile_slot(i)];
  if (t == kNoTile) {
    tiles_.emplace_back();
    t = static_cast<std::uint32_t>(tiles_.size());
  }
  return tiles_[t - 1];
}

void BeliefGrid::index_add(int i) {
  auto& pos = tile(i)->index_pos[offset(i)];
  if (pos >= 0) return;
  pos = static_cast<int>(has_block_.size());
  has_block_.push_back(i);
}

void BeliefGrid::index_remove(int i) {
  auto& pos = tile(i)->index_pos[offset(i)];
  if (pos < 0) return;
  const int last = has_block_.back();
  has_block_[static_cast<std::size_t>(pos)] = last;
  tile(last)->index_pos[offset(last)] = pos;
  has_block_.pop_back();
  pos = -1;
}

void BeliefGrid::prune() {
  for (std::size_t k = 0; k < has_block_.size();) {
    const int i = has_block_[k];
    if (tile(i)->cells[offset(i)].forget_at <= now_) {
      write(i, CellState::kUnknown, 0, 0.0);
    } else {
      ++k;
    }
  }
}

void BeliefGrid::write(int i, CellState s, std::uint8_t id, double tau) {
  // Unknown on a tile never made changes nothing (every cell there reads
  // Unknown and none is indexed), so it makes no tile.
  if (s == CellState::kUnknown && tile(i) == nullptr) return;
  ++generation_;
  Tile& t = make_tile(i);
  const unsigned o = offset(i);
  t.claimed &= ~(std::uint64_t{1} << o);
  if ((t.state[o] & kStateMask) == static_cast<std::uint8_t>(CellState::kHasBlock)) {
    const std::uint8_t old = t.id[o];
    if (block_cell_[old] == i) block_cell_[old] = -1;
    index_remove(i);
  }
  t.state[o] = static_cast<std::uint8_t>(s);
  if (s != CellState::kUnknown && !(tau > 0.0)) t.state[o] |= kZeroTau;
  t.id[o] = s == CellState::kHasBlock ? id : 0;
  Cell& c = t.cells[o];
  if (s == CellState::kUnknown) {
    c = Cell{};
    return;
  }
  c.tau0 = tau;
  c.t0 = static_cast<std::int32_t>(now_);
  const std::int64_t age = decay_->forget_age(tau);
  c.forget_at = age == DecayTable::kNever || now_ + age >= kNever32 ? kNever32 : static_cast<std::int32_t>(now_ + age);
  if (s == CellState::kHasBlock) {
    block_cell_[id] = i;
    index_add(i);
  }
}

void BeliefGrid::set(int i, CellState s, std::uint8_t id, double tau) {
  if (s == CellState::kHasBlock && id != 0) {
    const int other = block_cell_[id];
    if (other >= 0 && other != i) write(other, CellState::kEmpty, 0, empty_tau_ == EmptyTau::kObserved ? tau : 0.0);
  }
  write(i, s, id, tau);
}

void BeliefGrid::store_claim(int i, std::uint8_t id, double tau) {
  ++generation_;
  StoredClaim* slot = nullptr;
  for (StoredClaim& c : claims_) {
    if (c.id == id) slot = &c;
  }
  if (slot == nullptr) slot = &claims_.emplace_back();
  slot->cell = i;
  slot->id = id;
  slot->tau0 = tau;
  slot->t0 = static_cast<std::int32_t>(now_);
  slot->forget_at = kNever32;
}

void BeliefGrid::drop_claim(std::uint8_t id) {
  if (std::erase_if(claims_, [id](const StoredClaim& c) { return c.id == id; }) > 0) ++generation_;
}

void BeliefGrid::sighted_in_store(int i, std::uint8_t id) {
  // The block seen (anywhere: here it is an own sighting now) and any other
  // block claimed in this cell leave the store.
  if (std::erase_if(claims_, [i, id](const StoredClaim& c) { return c.id == id || c.cell == i; }) > 0) ++generation_;
}

void BeliefGrid::unsighted_in_store(int i) {
  // Sight corrects a grid cell believed to hold block k: k leaves the store too.
  if (state(i) != CellState::kHasBlock) return;
  drop_claim(tile(i)->id[offset(i)]);
}

void BeliefGrid::prune_claims() {
  // Called on every read of the store: only an actual removal is a change.
  if (std::erase_if(claims_, [this](const StoredClaim& c) { return c.forget_at <= now_; }) > 0) ++generation_;
}

}  // namespace waggle::robots
