#pragma once
// BeliefGrid: one robot's belief about every cell of the arena: a state
// (Unknown, Empty, HasBlock), a pheromone tau in [0, 1] and the block id it
// believes is there.
//
// Decay is lazy. The grid keeps its own clock (decay steps so far); decay()
// advances it by one step, which is tau <- (1 - rho) tau for every cell at
// once. A cell stores the tau it was given (tau0) and the step it was given at
// (t0); its tau now is tau0 * (1 - rho)^(now - t0), with (1 - rho)^k read from a
// DecayTable built by repeated multiplication, so for tau0 = 1 it is bit-equal
// to per-tick decay and otherwise within a few ulps of it.
//
// Forgetting: a cell whose tau is above 0 but below `forget_below` reads as
// Unknown (tau 0, no block). The step at which that happens is computed when
// the cell is written, so reads are O(1).
//
// Storage is sparse: cells live in tiles of 8 x 8, and a tile is made the first
// time one of its cells is written; a cell of a tile never made reads Unknown.
// A robot's memory therefore grows with the area it has come to know, not
// with the arena (a tile is 1,408 bytes; the tile table 4 bytes a tile).
//
// A small index holds the cells believed HasBlock (at most one cell per block
// id: believing block k at a cell moves it from any other cell, which then
// reads Empty), so selection and target choice never scan the whole grid.
//
// Where a claim heard from another robot lands (comm.claims, robots/comm_policy.h):
// in the grid itself like an own sighting, flagged as claimed (claimed()) until
// the robot sees the cell; or, under FORDYCA's 65f9cedf receive path, in a
// separate claim store beside the grid (store_claim()), keyed by block id: a
// stored claim leaves the cells alone, decays like a belief, is refreshed each
// time it is heard, and is removed only when the robot sees that block at
// another cell, sees another block in the claim's cell, picks the block up, or
// sees empty the grid cell where it had itself seen that block (FORDYCA removes
// a block from its store by id when sight corrects the block's cell). Seeing
// the claim's own cell empty does not remove it, and a stored claim is never
// forgotten (its tau decays; FORDYCA's store drops no entry for a low density).
//
// Not thread-safe; one per robot. The DecayTable is shared and must outlive it.
// REQUIRES: fewer than 2^31 - 1 decay steps (ticks) in a run.

#include <cstdint>
#include <limits>
#include <vector>

#include "robots/message.h"
#include "world/grid.h"

namespace waggle::robots {


// (1 - rho)^k for k = 0, 1, ... built by repeated multiplication, shared by the
// robots of one run. Immutable after construction, so safe to share read-only.
class DecayTable {
 public:
  // REQUIRES: 0 <= rho < 1, forget_below >= 0.
  DecayTable(double rho, double forget_below);

  double factor(std::int64_t age) const {
    if (age < static_cast<std::int64_t>(table_.size())) return table_[static_cast<std::size_t>(age)];
    return slow_factor(age);
  }
  // Smallest k >= 0 with tau0 * factor(k) < forget_below, or kNever if tau0 <= 0
  // or tau never falls below it.
  std::int64_t forget_age(double tau0) const;
  // forget_age(1.0), computed once.
  std::int64_t forget_age_one() const { return forget_age_one_; }
  double rho() const { return rho_; }
  double forget_below() const { return forget_below_; }

  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

 private:
  double slow_factor(std::int64_t age) const;
  double rho_, forget_below_;
  std::vector<double> table_;
  std::int64_t forget_age_one_ = kNever;
};

// The pheromone of an observed Empty cell (memory.empty_tau): kZero, tau 0
// (FORDYCA); kObserved, tau 1, decaying and forgotten like a block's.
enum class EmptyTau : std::uint8_t { kZero, kObserved };

class BeliefGrid {
 public:
  BeliefGrid(const world::GridGeometry& grid, const DecayTable& decay, EmptyTau empty_tau);

  const world::GridGeometry& grid() const { return grid_; }
  std::int64_t now() const { return now_; }

  // Bytes a grid of `cells` cells holds at most (every tile made: a bound for
  // memory checks before a run; a robot that knows little holds far less).
  static std::size_t memory_bytes(int cells) {
    const auto tiles = static_cast<std::size_t>(cells) / kTileCells + 1;
    return sizeof(BeliefGrid) + tiles * (sizeof(Tile) + sizeof(std::uint32_t)) + 256 * sizeof(int) + 64 * sizeof(int);
  }
  // Tiles made so far and the bytes they and the table hold.
  std::size_t tiles_made() const { return tiles_.size(); }
  std::size_t bytes_held() const {
    return sizeof(BeliefGrid) + tiles_.capacity() * sizeof(Tile) + tile_of_.capacity() * sizeof(std::uint32_t) +
           (has_block_.capacity() + block_cell_.capacity()) * sizeof(int);
  }

  // One decay step for every cell (O(1)).
  void decay() {
    ++now_;
    ++generation_;
  }
  // Changes whenever anything a read could see changes (a write, a decay
  // step, the claim store): equal generations, equal answers to every query.
  std::uint64_t generation() const { return generation_; }

  CellState state(int i) const {
    const Tile* t = tile(i);
    return t == nullptr ? CellState::kUnknown : state_at(*t, offset(i));
  }
  double tau(int i) const {
    const Tile* t = tile(i);
    if (t == nullptr) return 0.0;
    const unsigned o = offset(i);
    const std::uint8_t raw = t->state[o];
    if (raw == static_cast<std::uint8_t>(CellState::kUnknown) || (raw & kZeroTau)) return 0.0;
    const Cell& c = t->cells[o];
    if (c.forget_at <= now_) return 0.0;
    return c.tau0 * decay_->factor(now_ - c.t0);
  }
  // The believed block id (0 unless the cell reads HasBlock).
  std::uint8_t block(int i) const { return state(i) == CellState::kHasBlock ? tile(i)->id[offset(i)] : 0; }

  // Line-of-sight observations: a block with id `id` (tau 1), or an empty cell.
  // A cell seen again as it is believed (the common case: most of a line of
  // sight is what the robot saw a tick ago) is refreshed in place, exactly as
  // set() would leave it.
  void observe_block(int i, std::uint8_t id) {
    if (!claims_.empty()) sighted_in_store(i, id);
    if (Tile* t = tile(i); t != nullptr && refresh_if_unchanged(*t, offset(i), i, id)) return;
    set_seen(i, id);
  }
  void observe_empty(int i) {
    if (!claims_.empty()) unsighted_in_store(i);
    if (Tile* t = tile(i); t != nullptr && refresh_if_unchanged(*t, offset(i), i, 0)) return;
    set_seen(i, 0);
  }
  // One cell of a line of sight at column x, row y (index i): returns the
  // state believed before, then observes `truth` there (a block id, or 0
  // for an empty cell) as observe_block() or observe_empty() would, with one
  // tile lookup and no division for the common case.
  CellState observe_at(unsigned x, unsigned y, int i, std::uint8_t truth) {
    if (claims_.empty()) {
      const std::uint32_t slot = tile_of_[(y / kTileSide) * tiles_per_row_ + x / kTileSide];
      if (slot != kNoTile) {
        Tile& t = tiles_[slot - 1];
        const unsigned o = (y % kTileSide) * kTileSide + x % kTileSide;
        const CellState old = state_at(t, o);
        if (!refresh_if_unchanged(t, o, i, truth)) set_seen(i, truth);
        return old;
      }
    }
    const CellState old = state(i);
    if (truth != 0) observe_block(i, truth);
    else observe_empty(i);
    return old;
  }
  // Sets a cell's belief (an observation or an accepted packet). HasBlock with
  // id k removes k from any other cell it was believed on (that cell becomes
  // Empty, with the Empty tau rule). Unknown clears the cell.
  void set(int i, CellState s, std::uint8_t id, double tau);

  // Cells believed HasBlock now (forgotten ones are dropped first). The order is
  // deterministic but unspecified; callers break ties by cell index.
  const std::vector<int>& has_block_cells() {
    prune();
    return has_block_;
  }

  // An accepted claim written into the grid (comm.claims = belief): set(), and
  // the cell is flagged claimed until the next observation of it.
  void set_claimed(int i, CellState s, std::uint8_t id, double tau) {
    set(i, s, id, tau);
    if (s != CellState::kUnknown) make_tile(i).claimed |= std::uint64_t{1} << offset(i);
  }
  // True when cell i's belief came from a claim and the robot has not seen the
  // cell since.
  bool claimed(int i) const {
    const Tile* t = tile(i);
    return t != nullptr && ((t->claimed >> offset(i)) & 1u) != 0;
  }

  // The claim store (comm.claims = store). One entry per block id.
  struct StoredClaim {
    int cell = -1;
    std::uint8_t id = 0;
    double tau0 = 0.0;
    std::int32_t t0 = 0;
    std::int32_t forget_at = kNever32;
  };
  // Stores (or refreshes) the claim that block `id` is at cell i, with tau.
  void store_claim(int i, std::uint8_t id, double tau);
  // The stored claims now (forgotten ones are dropped first), in store order.
  const std::vector<StoredClaim>& stored_claims() {
    prune_claims();
    return claims_;
  }
  // The stored claim about cell i, or null.
  const StoredClaim* stored_claim_at(int i) const {
    for (const StoredClaim& c : claims_) {
      if (c.cell == i && c.forget_at > now_) return &c;
    }
    return nullptr;
  }
  double claim_tau(const StoredClaim& c) const { return c.tau0 * decay_->factor(now_ - c.t0); }
  // Removes the stored claim about block `id` (picked up).
  void drop_claim(std::uint8_t id);

 private:
  // 16 bytes: steps are stored in 32 bits (a run of up to 2^31 - 1 ticks).
  struct Cell {
    double tau0 = 0.0;
    std::int32_t t0 = 0;
    std::int32_t forget_at = kNever32;
  };
  static constexpr std::int32_t kNever32 = std::numeric_limits<std::int32_t>::max();

  // state holds the CellState, with kZeroTau set when the cell's tau is 0
  // (an Empty cell under the FORDYCA rule): such cells are answered from this
  // byte array alone, without touching cells, which keeps line-of-sight and
  // receive checks in cache.
  static constexpr std::uint8_t kZeroTau = 0x80;
  static constexpr std::uint8_t kStateMask = 0x7f;
  static constexpr int kTileSide = 8;
  static constexpr std::size_t kTileCells = kTileSide * kTileSide;
  static constexpr std::uint32_t kNoTile = 0;  // tile_of_ holds index + 1
  struct Tile {
    Tile() {
      for (auto& s : state) s = static_cast<std::uint8_t>(CellState::kUnknown);
      for (auto& p : index_pos) p = -1;
    }
    Cell cells[kTileCells];
    std::uint8_t state[kTileCells];
    std::uint8_t id[kTileCells] = {};
    std::int32_t index_pos[kTileCells];  // position in has_block_, -1 if absent
    std::uint64_t claimed = 0;           // bit o: cell o's belief came from a claim (set_claimed)
  };

  // Cell index -> (tile, offset): row y = i / width by a multiply (exact for
  // the grid's sizes), then 8 x 8 tiles in row-major order.
  unsigned row(int i) const { return static_cast<unsigned>((static_cast<std::uint64_t>(i) * row_magic_) >> 40); }
  std::size_t tile_slot(int i) const {
    const unsigned y = row(i), x = static_cast<unsigned>(i) - y * width_;
    return (y / kTileSide) * tiles_per_row_ + x / kTileSide;
  }
  unsigned offset(int i) const {
    const unsigned y = row(i), x = static_cast<unsigned>(i) - y * width_;
    return (y % kTileSide) * kTileSide + x % kTileSide;
  }
  const Tile* tile(int i) const {
    const std::uint32_t t = tile_of_[tile_slot(i)];
    return t == kNoTile ? nullptr : &tiles_[t - 1];
  }
  Tile* tile(int i) {
    const std::uint32_t t = tile_of_[tile_slot(i)];
    return t == kNoTile ? nullptr : &tiles_[t - 1];
  }
  Tile& make_tile(int i);
  // The state cell o of tile t reads as now (state() once the tile is found).
  CellState state_at(const Tile& t, unsigned o) const {
    const std::uint8_t raw = t.state[o];
    if (raw & kZeroTau) return static_cast<CellState>(raw & kStateMask);  // tau 0: never forgotten
    const auto s = static_cast<CellState>(raw);
    if (s != CellState::kUnknown && t.cells[o].forget_at <= now_) return CellState::kUnknown;
    return s;
  }
  // A sighting of `truth` (a block id, or 0: empty) at cell o of tile t
  // (index i) that leaves the cell's state and block as they are: refreshed
  // in place as set() would leave it (an Empty cell of tau 0 needs nothing),
  // and true. False when the sighting changes the cell: set_seen() does it.
  bool refresh_if_unchanged(Tile& t, unsigned o, int i, std::uint8_t truth) {
    const std::uint8_t raw = t.state[o];
    if (truth != 0) {
      if (raw != static_cast<std::uint8_t>(CellState::kHasBlock) || t.id[o] != truth || block_cell_[truth] != i)
        return false;
      refresh(t, o);
      move_to_index_end(t, o, i);
      return true;
    }
    if (empty_tau_ == EmptyTau::kZero) return raw == (static_cast<std::uint8_t>(CellState::kEmpty) | kZeroTau);
    if (raw != static_cast<std::uint8_t>(CellState::kEmpty)) return false;
    refresh(t, o);
    return true;
  }
  // A sighting written in full: HasBlock with tau 1, or Empty with the Empty tau rule.
  void set_seen(int i, std::uint8_t truth) {
    if (truth != 0) set(i, CellState::kHasBlock, truth, 1.0);
    else set(i, CellState::kEmpty, 0, empty_tau_ == EmptyTau::kObserved ? 1.0 : 0.0);
  }
  // What write() does to a cell that keeps its state and id, given tau 1.
  void refresh(Tile& t, unsigned o) {
    ++generation_;
    t.claimed &= ~(std::uint64_t{1} << o);
    Cell& c = t.cells[o];
    c.tau0 = 1.0;
    c.t0 = static_cast<std::int32_t>(now_);
    const std::int64_t age = decay_->forget_age_one();
    c.forget_at =
        age == DecayTable::kNever || now_ + age >= kNever32 ? kNever32 : static_cast<std::int32_t>(now_ + age);
  }
  // What write()'s index_remove() then index_add() do to an indexed cell:
  // it moves to the end of has_block_, the last cell taking its place.
  void move_to_index_end(Tile& t, unsigned o, int i) {
    std::int32_t& pos = t.index_pos[o];
    const auto last = static_cast<std::int32_t>(has_block_.size()) - 1;
    if (pos == last) return;
    const int moved = has_block_.back();
    has_block_[static_cast<std::size_t>(pos)] = moved;
    tile(moved)->index_pos[offset(moved)] = pos;
    has_block_.back() = i;
    pos = last;
  }

  void index_add(int i);
  void index_remove(int i);
  void prune();
  void write(int i, CellState s, std::uint8_t id, double tau);
  void sighted_in_store(int i, std::uint8_t id);
  void unsighted_in_store(int i);
  void prune_claims();

  world::GridGeometry grid_;
  const DecayTable* decay_;
  EmptyTau empty_tau_;
  std::int64_t now_ = 0;
  std::uint64_t generation_ = 0;
  unsigned width_;
  std::uint64_t row_magic_;
  std::size_t tiles_per_row_;
  std::vector<std::uint32_t> tile_of_;  // by tile slot: index + 1 into tiles_, kNoTile if not made
  std::vector<Tile> tiles_;
  std::vector<int> has_block_;      // cells believed HasBlock (may hold forgotten ones until prune)
  std::vector<int> block_cell_;     // by block id: the cell believed to hold it, -1 if none
  std::vector<StoredClaim> claims_;  // the claim store (comm.claims = store); usually a handful
};

}  // namespace waggle::robots
