#include "world/footbot_proximity.h"

#include <cmath>
#include <limits>
#include <numbers>

namespace waggle::world {

double FootbotProximity::sensor_bearing(int k) {
  double b = std::numbers::pi / 24.0 + k * (std::numbers::pi / 12.0);
  if (b > std::numbers::pi) b -= 2.0 * std::numbers::pi;
  return b;
}

namespace {

// The nearest t in [0, kRangeM] with |p + t u - c| = r (u a unit vector), or
// -1. A ray that starts inside the disc (bodies pressed within the slop)
// meets it at t = 0.
double ray_circle(double px, double py, double ux, double uy, double cx, double cy, double r) {
  const double fx = px - cx, fy = py - cy;
  const double b = fx * ux + fy * uy;
  const double c = fx * fx + fy * fy - r * r;
  if (c <= 0.0) return 0.0;
  if (b >= 0.0) return -1.0;  // outside and pointing away
  const double disc = b * b - c;
  if (disc < 0.0) return -1.0;
  const double t = -b - std::sqrt(disc);
  return t <= FootbotProximity::kRangeM ? t : -1.0;
}

// The ray's distance to the nearest of the four walls, or -1.
double ray_walls(double px, double py, double ux, double uy, double w, double h) {
  double best = -1.0;
  const auto consider = [&](double t) {
    if (t >= 0.0 && t <= FootbotProximity::kRangeM && (best < 0.0 || t < best)) best = t;
  };
  if (ux < 0.0) consider(-px / ux);
  if (ux > 0.0) consider((w - px) / ux);
  if (uy < 0.0) consider(-py / uy);
  if (uy > 0.0) consider((h - py) / uy);
  if (px <= 0.0 || px >= w || py <= 0.0 || py >= h) best = 0.0;  // the ring's edge is in a wall
  return best;
}

}  // namespace

double FootbotProximity::ray_distance(const Swarm& swarm, int i, int k) {
  const double r = swarm.radius_m();
  const double a = swarm.heading(i) + sensor_bearing(k);
  const double ux = std::cos(a), uy = std::sin(a);
  const double px = swarm.x(i) + r * ux, py = swarm.y(i) + r * uy;
  double best = ray_walls(px, py, ux, uy, swarm.width_m(), swarm.height_m());
  swarm.for_each_near(swarm.x(i), swarm.y(i), 2.0 * r + kRangeM, i, [&](int j) {
    const double t = ray_circle(px, py, ux, uy, swarm.x(j), swarm.y(j), r);
    if (t >= 0.0 && (best < 0.0 || t < best)) best = t;
  });
  return best;
}

namespace {

// Whether anything lies within reach of robot i's rays (the common case is not).
bool anything_near(const Swarm& swarm, int i) {
  const double r = swarm.radius_m();
  const double x = swarm.x(i), y = swarm.y(i);
  const double reach = r + FootbotProximity::kRangeM, far = 2.0 * r + FootbotProximity::kRangeM;
  bool near = x < reach || y < reach || swarm.width_m() - x < reach || swarm.height_m() - y < reach;
  if (!near) {
    swarm.for_each_near(x, y, far, i, [&](int j) {
      const double dx = swarm.x(j) - x, dy = swarm.y(j) - y;
      if (dx * dx + dy * dy < far * far) near = true;
    });
  }
  return near;
}

// Calls fn(reading, bearing) for each threatening reading of robot i's ring,
// in ring order.
template <class F>
void for_each_threat(const Swarm& swarm, int i, F&& fn) {
  if (!anything_near(swarm, i)) return;
  for (int k = 0; k < FootbotProximity::kSensors; ++k) {
    const double bearing = FootbotProximity::sensor_bearing(k);
    if (std::fabs(bearing) > FootbotProximity::kThreatBearingRad) continue;
    const double d = FootbotProximity::ray_distance(swarm, i, k);
    if (d < 0.0) continue;
    const double reading = std::exp(-d);
    if (reading >= FootbotProximity::kThreatDelta) fn(reading, bearing);
  }
}

}  // namespace

ProximityThreat FootbotProximity::fordyca_threat(const Swarm& swarm, int i) {
  ProximityThreat out;
  double cx = 0.0, cy = 0.0;  // the choice as a vector (value, bearing)
  for_each_threat(swarm, i, [&](double reading, double bearing) {
    const double rx = reading * std::cos(bearing), ry = reading * std::sin(bearing);
    const double c = std::hypot(cx, cy);
    if (c <= std::numeric_limits<double>::epsilon() || std::hypot(swarm.x(i) - rx, swarm.y(i) - ry) < c) {
      cx = rx;
      cy = ry;
      out = {true, reading, bearing};
    }
  });
  return out;
}

ProximityThreat FootbotProximity::nearest_threat(const Swarm& swarm, int i) {
  ProximityThreat out;
  for_each_threat(swarm, i, [&](double reading, double bearing) {
    if (!out.found || reading > out.reading) out = {true, reading, bearing};
  });
  return out;
}

}  // namespace waggle::world
