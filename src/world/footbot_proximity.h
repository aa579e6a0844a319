#pragma once
// The foot-bot's proximity ring as a controller reads it (robots.physics =
// chipmunk). ARGoS 3's foot-bot carries 24 infrared proximity sensors in a
// ring at its body's edge, the first at 7.5 degrees left of the heading and
// then every 15 degrees; each casts a ray 0.1 m outwards from the edge and
// reads exp(-d) for the nearest thing the ray meets at distance d along it
// (0 when it meets nothing). Here the rays meet other robots' discs and the
// arena's four walls, exactly (ray against circle and line), with no noise,
// as ARGoS's default sensor has none.
//
// What FORDYCA's controller makes of the readings: a reading is a threat when
// it is at least its delta (1e-4 in the paper's template, so any hit) and its
// bearing lies within +-150 degrees of the heading (5 pi / 6; the four rays
// behind are ignored). Of the threats the controller steers away from one.
// FORDYCA's loop (rcppsw's closest_prox_obj) keeps a reading r, as the
// vector (value, bearing), over the current choice c when |p - r| < |c|, p
// the robot's arena position in metres: away from the arena's corner at the
// origin that never holds, so it keeps the first threat in ring order (from
// 7.5 degrees left of the heading, anticlockwise). fordyca_threat() makes
// that choice, nearest_threat() the strongest (nearest) reading, which is what
// the loop's name says it finds.
#include "world/swarm.h"

namespace waggle::world {

struct ProximityThreat {
  bool found = false;
  double reading = 0.0;      // exp(-d), in (exp(-kRangeM), 1]
  double bearing_rad = 0.0;  // of the ray, relative to the heading, in (-pi, pi]
};

class FootbotProximity {
 public:
  static constexpr int kSensors = 24;
  static constexpr double kRangeM = 0.1;
  // Bearing of sensor k relative to the heading: pi/24 + k pi/12.
  static double sensor_bearing(int k);
  // A threat needs this bearing or less in magnitude (FORDYCA: 5 pi / 6).
  static constexpr double kThreatBearingRad = 5.0 * 3.14159265358979323846 / 6.0;
  static constexpr double kThreatDelta = 1e-4;

  // The distance along sensor k's ray of robot i (in swarm) to the nearest
  // disc or wall, or a negative number when the ray meets nothing within
  // kRangeM. The robot's own disc is skipped.
  static double ray_distance(const Swarm& swarm, int i, int k);
  // The strongest threatening reading of robot i's ring.
  static ProximityThreat nearest_threat(const Swarm& swarm, int i);
  // The threatening reading FORDYCA's controller steers away from (above).
  static ProximityThreat fordyca_threat(const Swarm& swarm, int i);
};

}  // namespace waggle::world
