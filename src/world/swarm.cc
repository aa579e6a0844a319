#include "world/swarm.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace waggle::world {

Swarm::Swarm(int count, double radius_m, double width_m, double height_m, double bucket_m)
    : radius_m_(radius_m), width_m_(width_m), height_m_(height_m), inv_bucket_m_(1.0 / bucket_m) {
  if (!(radius_m > 0) || !(width_m > 0) || !(height_m > 0) || !(bucket_m >= 2 * radius_m) || count < 0) {
    throw std::invalid_argument("swarm: radius, arena and bucket sizes must be positive, bucket >= diameter");
  }
  bw_ = static_cast<int>(std::ceil(width_m * inv_bucket_m_)) + 1;
  bh_ = static_cast<int>(std::ceil(height_m * inv_bucket_m_)) + 1;
  const auto n = static_cast<std::size_t>(count);
  x_.assign(n, 0.0);
  y_.assign(n, 0.0);
  heading_.assign(n, 0.0);
  next_.assign(n, -1);
  prev_.assign(n, -1);
  bucket_.assign(n, -1);
  head_.assign(static_cast<std::size_t>(bw_ * bh_), -1);
}

int Swarm::bucket_of(double x_m, double y_m) const {
  int bx = static_cast<int>(x_m * inv_bucket_m_), by = static_cast<int>(y_m * inv_bucket_m_);
  bx = bx < 0 ? 0 : (bx >= bw_ ? bw_ - 1 : bx);
  by = by < 0 ? 0 : (by >= bh_ ? bh_ - 1 : by);
  return by * bw_ + bx;
}

void Swarm::link(int i, int b) {
  const auto u = static_cast<std::size_t>(i);
  bucket_[u] = b;
  prev_[u] = -1;
  next_[u] = head_[static_cast<std::size_t>(b)];
  if (next_[u] >= 0) prev_[static_cast<std::size_t>(next_[u])] = i;
  head_[static_cast<std::size_t>(b)] = i;
}

void Swarm::unlink(int i) {
  const auto u = static_cast<std::size_t>(i);
  if (bucket_[u] < 0) return;
  if (prev_[u] >= 0) next_[static_cast<std::size_t>(prev_[u])] = next_[u];
  else head_[static_cast<std::size_t>(bucket_[u])] = next_[u];
  if (next_[u] >= 0) prev_[static_cast<std::size_t>(next_[u])] = prev_[u];
  bucket_[u] = -1;
  next_[u] = prev_[u] = -1;
}

bool Swarm::fits(int i, double x_m, double y_m) const {
  const double r = radius_m_;
  if (x_m < r || y_m < r || x_m > width_m_ - r || y_m > height_m_ - r) return false;
  const double min_d2 = 4.0 * r * r;
  bool ok = true;
  for_each_near(x_m, y_m, 2.0 * r, i, [&](int j) {
    const double dx = x_[static_cast<std::size_t>(j)] - x_m, dy = y_[static_cast<std::size_t>(j)] - y_m;
    if (dx * dx + dy * dy < min_d2) ok = false;
  });
  return ok;
}

bool Swarm::place(int i, double x_m, double y_m, double heading_rad) {
  if (!fits(i, x_m, y_m)) return false;
  unlink(i);
  const auto u = static_cast<std::size_t>(i);
  x_[u] = x_m;
  y_[u] = y_m;
  heading_[u] = heading_rad;
  link(i, bucket_of(x_m, y_m));
  return true;
}

void Swarm::place_random(core::Rng& rng, double x0_m, double x1_m, double y0_m, double y1_m) {
  for (int i = 0; i < size(); ++i) unlink(i);
  for (int i = 0; i < size(); ++i) {
    int attempts = 0;
    for (;;) {
      const double x = rng.uniform(x0_m, x1_m), y = rng.uniform(y0_m, y1_m);
      const double h = rng.uniform(-std::numbers::pi, std::numbers::pi);
      if (place(i, x, y, h)) break;
      if (++attempts > 100000) throw std::runtime_error("swarm: start region too crowded to place the robots");
    }
  }
}

double Swarm::move(int i, double dx_m, double dy_m) {
  const auto u = static_cast<std::size_t>(i);
  double f = 1.0;
  for (int k = 0; k < 3; ++k, f *= 0.5) {
    const double nx = x_[u] + f * dx_m, ny = y_[u] + f * dy_m;
    if (fits(i, nx, ny)) {
      x_[u] = nx;
      y_[u] = ny;
      const int b = bucket_of(nx, ny);
      if (b != bucket_[u]) {
        unlink(i);
        link(i, b);
      }
      return f;
    }
  }
  return 0.0;
}

void Swarm::set_pose(int i, double x_m, double y_m, double heading_rad) {
  const auto u = static_cast<std::size_t>(i);
  x_[u] = x_m;
  y_[u] = y_m;
  heading_[u] = heading_rad;
  const int b = bucket_of(x_m, y_m);
  if (b != bucket_[u]) {
    unlink(i);
    link(i, b);
  }
}

int Swarm::count_overlaps() const {
  int n = 0;
  const double min_d2 = 4.0 * radius_m_ * radius_m_;
  for (int i = 0; i < size(); ++i) {
    if (bucket_[static_cast<std::size_t>(i)] < 0) continue;
    for_each_near(x(i), y(i), 2.0 * radius_m_, i, [&](int j) {
      if (j <= i) return;
      const double dx = x(j) - x(i), dy = y(j) - y(i);
      if (dx * dx + dy * dy < min_d2) ++n;
    });
  }
  return n;
}

}  // namespace waggle::world
