#pragma once
// Swarm: the robots' bodies as the world sees them (discs of one radius, with a
// position and heading), and a uniform-grid spatial index of their positions
// for avoidance and contact checks.
//
// Invariant: no two discs overlap (centre distance >= 2 * radius) and every
// disc lies inside the walls. move() enforces it: a step that would break it is
// shortened, and refused if even the shortened step would.
//
// Flat arrays indexed by robot id; the index is an intrusive linked list per
// bucket (no allocation after construction). Not thread-safe.

#include <cstdint>
#include <vector>

#include "core/rng.h"

namespace waggle::world {

class Swarm {
 public:
  // `bucket_m` is the spatial index's bucket side; queries of a radius up to
  // bucket_m visit 3 x 3 buckets. REQUIRES: width_m, height_m, radius_m > 0.
  Swarm(int count, double radius_m, double width_m, double height_m, double bucket_m = 0.5);

  int size() const { return static_cast<int>(x_.size()); }
  double radius_m() const { return radius_m_; }
  double width_m() const { return width_m_; }
  double height_m() const { return height_m_; }
  double x(int i) const { return x_[static_cast<std::size_t>(i)]; }
  double y(int i) const { return y_[static_cast<std::size_t>(i)]; }
  double heading(int i) const { return heading_[static_cast<std::size_t>(i)]; }
  void set_heading(int i, double rad) { heading_[static_cast<std::size_t>(i)] = rad; }

  // Places every robot uniformly in [x0, x1) x [y0, y1) without overlaps, with
  // a uniform heading, by rejection. Throws std::runtime_error if the region is
  // too crowded to place them.
  void place_random(core::Rng& rng, double x0_m, double x1_m, double y0_m, double y1_m);

  // Puts robot i at (x, y) if the disc fits there (inside the walls, no
  // overlap with robots already placed); returns false and leaves it otherwise.
  // Robots not yet placed are ignored.
  bool place(int i, double x_m, double y_m, double heading_rad);

  // True if robot i could stand at (x, y): inside the walls and overlapping no
  // other placed robot.
  bool fits(int i, double x_m, double y_m) const;

  // Moves robot i by (dx, dy): the whole step if it fits, else half, else a
  // quarter, else not at all. Returns the fraction of the step taken.
  double move(int i, double dx_m, double dy_m);

  // Calls fn(j) for every placed robot j != skip whose bucket lies within
  // `r_m` of (x, y) (a superset of those within r_m; the caller tests the
  // distance). REQUIRES: r_m <= bucket_m.
  template <class F>
  void for_each_near(double x_m, double y_m, double r_m, int skip, F&& fn) const;

  // Puts robot i at (x, y) facing heading_rad without the checks of move():
  // for a body whose motion another model decides (FootbotWorld under
  // robots.physics = chipmunk), whose bodies may overlap within its slop.
  void set_pose(int i, double x_m, double y_m, double heading_rad);

  // Pairs of overlapping discs (O(n) via the index); 0 when the invariant holds.
  int count_overlaps() const;

 private:
  int bucket_of(double x_m, double y_m) const;
  void link(int i, int b);
  void unlink(int i);

  double radius_m_, width_m_, height_m_, inv_bucket_m_;
  int bw_, bh_;
  std::vector<double> x_, y_, heading_;
  std::vector<int> head_, next_, prev_, bucket_;
};

template <class F>
void Swarm::for_each_near(double x_m, double y_m, double r_m, int skip, F&& fn) const {
  int bx0 = static_cast<int>((x_m - r_m) * inv_bucket_m_), bx1 = static_cast<int>((x_m + r_m) * inv_bucket_m_);
  int by0 = static_cast<int>((y_m - r_m) * inv_bucket_m_), by1 = static_cast<int>((y_m + r_m) * inv_bucket_m_);
  if (x_m - r_m < 0) bx0 = 0;
  if (y_m - r_m < 0) by0 = 0;
  if (bx1 >= bw_) bx1 = bw_ - 1;
  if (by1 >= bh_) by1 = bh_ - 1;
  for (int by = by0; by <= by1; ++by) {
    for (int bx = bx0; bx <= bx1; ++bx) {
      for (int j = head_[static_cast<std::size_t>(by * bw_ + bx)]; j >= 0; j = next_[static_cast<std::size_t>(j)]) {
        if (j != skip) fn(j);
      }
    }
  }
}

}  // namespace waggle::world
