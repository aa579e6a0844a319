#pragma once
// Internal to net/medium.cc and net/medium_delivery.cc: the medium's
// constants and its spatial hash. Nothing else includes it.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "net/medium.h"

namespace waggle::net {

inline constexpr std::uint8_t kItemCorrupted = 1;
inline constexpr std::uint8_t kItemDuplicate = 2;
inline constexpr std::uint32_t kNone = UINT32_MAX;
// Pending batches a new frame may join (a few: equal arrival times come in runs).
inline constexpr std::size_t kRecentBatches = 4;
// Spatial hash cells are reach / kGridSpan wide (measured: 2 or 3, with 25 or
// 49 smaller cells a query, were no faster than 1 at the paper density).
inline constexpr int kGridSpan = 1;
// Positions beyond this (m) are refused: they would overflow cell coordinates.
inline constexpr double kMaxCoordinate_m = 1e9;
// The dense grid never grows beyond this many cells.
inline constexpr std::int64_t kMaxCells = std::int64_t{1} << 24;

// t + latency, saturating at Time::max(): a frame due after the end of
// simulated time arrives at its last nanosecond. REQUIRES: latency >= 0.
inline std::int64_t arrival_after(std::int64_t t_ns, std::int64_t latency_ns) {
  std::int64_t at = 0;
  if (__builtin_add_overflow(t_ns, latency_ns, &at)) [[unlikely]]
    at = core::Time::max().count_ns();
  return at;
}

// ---------------------------------------------------------------------------
// Spatial hash: a dense grid of square cells of side >= the reach, each cell an
// intrusive doubly linked list of nodes, so a move is O(1) and never allocates.
// The grid grows (rebuilt in O(N + cells)) when a node leaves its bounds. A
// broadcast scans the 3 x 3 cells around the sender.

class Medium::Grid {
 public:
  // Cells of side reach / span; a query scans (2 span + 1)^2 cells.
  Grid(double reach_m, int span)
      : inv_cell_(std::isfinite(reach_m) && reach_m > 0.0 ? span / reach_m : 0.0), span_(span) {}

  void add(NodeId id, double x, double y) {
    hidden_.push_back(0);
    next_.push_back(kNone);
    prev_.push_back(kNone);
    cell_.push_back(kNone);
    cx_.push_back(0);
    cy_.push_back(0);
    place(id, x, y);
  }

  void move(NodeId id, double x, double y) {
    if (hidden_[id] != 0) return;  // placed where it is when shown again
    const std::int64_t cx = coord(x);
    const std::int64_t cy = coord(y);
    if (cx == cx_[id] && cy == cy_[id] && cell_[id] != kNone) return;
    unlink(id);
    place(id, x, y);
  }

  // A hidden node lies in no cell, so no query finds it; shown again, it is
  // placed at (x, y).
  bool hidden(NodeId id) const { return hidden_[id] != 0; }
  void set_hidden(NodeId id, bool hidden, double x, double y) {
    if (hidden) {
      if (cell_[id] != kNone) unlink(id);
      hidden_[id] = 1;
    } else if (hidden_[id] != 0) {
      hidden_[id] = 0;
      place(id, x, y);
    }
  }

  // Calls f(id) for every node in the cells the box [x0, x1] x [y0, y1]
  // touches (clamped to the grid: nodes all lie inside it), rows of cells in
  // increasing y, cells in increasing x.
  template <class F>
  void for_box(double x0, double y0, double x1, double y1, F&& f) const {
    const std::int64_t gx0 = std::max<std::int64_t>(coord(x0) - ox_, 0);
    const std::int64_t gx1 = std::min<std::int64_t>(coord(x1) - ox_, w_ - 1);
    const std::int64_t gy0 = std::max<std::int64_t>(coord(y0) - oy_, 0);
    const std::int64_t gy1 = std::min<std::int64_t>(coord(y1) - oy_, h_ - 1);
    for (std::int64_t gy = gy0; gy <= gy1; ++gy) {
      for (std::int64_t gx = gx0; gx <= gx1; ++gx) {
        for (std::uint32_t n = head_[static_cast<std::size_t>(gy * w_ + gx)]; n != kNone;
             n = next_[n])
          f(n);
      }
    }
  }

  // Calls f(id) for every node in the 3 x 3 cells around (x, y).
  template <class F>
  void for_near(double x, double y, F&& f) const {
    const std::int64_t cx = coord(x) - ox_;
    const std::int64_t cy = coord(y) - oy_;
    const std::int64_t x0 = std::max<std::int64_t>(cx - span_, 0);
    const std::int64_t x1 = std::min<std::int64_t>(cx + span_, w_ - 1);
    const std::int64_t y0 = std::max<std::int64_t>(cy - span_, 0);
    const std::int64_t y1 = std::min<std::int64_t>(cy + span_, h_ - 1);
    for (std::int64_t gy = y0; gy <= y1; ++gy) {
      for (std::int64_t gx = x0; gx <= x1; ++gx) {
        for (std::uint32_t n = head_[static_cast<std::size_t>(gy * w_ + gx)]; n != kNone;
             n = next_[n])
          f(n);
      }
    }
  }

 private:
  std::int64_t coord(double v) const {
    return static_cast<std::int64_t>(std::floor(v * inv_cell_));
  }

  void unlink(NodeId id) {
    const std::uint32_t c = cell_[id];
    if (prev_[id] != kNone) {
      next_[prev_[id]] = next_[id];
    } else {
      head_[c] = next_[id];
    }
    if (next_[id] != kNone) prev_[next_[id]] = prev_[id];
    next_[id] = prev_[id] = cell_[id] = kNone;
  }

  void link(NodeId id) {
    const auto c = static_cast<std::uint32_t>((cy_[id] - oy_) * w_ + (cx_[id] - ox_));
    cell_[id] = c;
    prev_[id] = kNone;
    next_[id] = head_[c];
    if (head_[c] != kNone) prev_[head_[c]] = id;
    head_[c] = id;
  }

  void place(NodeId id, double x, double y) {
    cx_[id] = coord(x);
    cy_[id] = coord(y);
    if (w_ == 0 || cx_[id] < ox_ || cx_[id] >= ox_ + w_ || cy_[id] < oy_ || cy_[id] >= oy_ + h_) {
      regrow(cx_[id], cy_[id]);
    }
    link(id);
  }

  // Grows the bounds to include cell (cx, cy) with a margin, and relinks
  // every placed node (in id order, so the result does not depend on history).
  void regrow(std::int64_t cx, std::int64_t cy) {
    std::int64_t x0 = cx, x1 = cx, y0 = cy, y1 = cy;
    if (w_ > 0) {
      x0 = std::min(x0, ox_);
      x1 = std::max(x1, ox_ + w_ - 1);
      y0 = std::min(y0, oy_);
      y1 = std::max(y1, oy_ + h_ - 1);
    }
    const std::int64_t mx = std::max<std::int64_t>(4, (x1 - x0 + 1) / 2);
    const std::int64_t my = std::max<std::int64_t>(4, (y1 - y0 + 1) / 2);
    x0 -= mx;
    x1 += mx;
    y0 -= my;
    y1 += my;
    const std::int64_t w = x1 - x0 + 1;
    const std::int64_t h = y1 - y0 + 1;
    if (w > kMaxCells / h) {
      throw std::invalid_argument(
          "node positions span too large an area for the medium's spatial hash (" +
          std::to_string(w) + " x " + std::to_string(h) + " cells)");
    }
    ox_ = x0;
    oy_ = y0;
    w_ = w;
    h_ = h;
    head_.assign(static_cast<std::size_t>(w * h), kNone);
    // The node being placed is unlinked (cell kNone); place() links it.
    for (std::uint32_t id = 0; id < next_.size(); ++id) {
      if (cell_[id] != kNone) link(id);
    }
  }

  double inv_cell_;
  int span_;
  std::int64_t ox_ = 0, oy_ = 0, w_ = 0, h_ = 0;
  std::vector<std::uint32_t> head_;
  std::vector<std::uint32_t> next_, prev_, cell_;
  std::vector<std::int64_t> cx_, cy_;
  std::vector<std::uint8_t> hidden_;
};

template <class F>
void Medium::Layout::for_box(double x0_m, double y0_m, double x1_m, double y1_m, F&& f) const {
  // Bounds beyond every position (infinite ones too) clamp to the grid.
  constexpr double kFar = 4 * kMaxCoordinate_m;
  m_.grid_->for_box(std::max(x0_m, -kFar), std::max(y0_m, -kFar), std::min(x1_m, kFar), std::min(y1_m, kFar),
                    std::forward<F>(f));
}

}  // namespace waggle::net
