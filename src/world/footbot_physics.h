#pragma once
// FootbotWorld: robot bodies as ARGoS's 2D dynamics engine ("dynamics2d")
// models its foot-bot, on the Chipmunk 7 physics engine (Debian's
// libchipmunk; ARGoS embeds Chipmunk 6, of the same family). The facts are
// those of ARGoS 3.0.0-beta54, the release the paper's FORDYCA runs on
// (docs/fordyca.md):
//
//  - body: a disc of radius kRadiusM and mass kMassKg, elasticity 0 and
//    friction 0.7 against other bodies; its moment of inertia is that of a
//    disc of twice the radius (ARGoS passes the diameter where Chipmunk's
//    cpMomentForCircle takes a radius; kept, as it is what ARGoS simulates);
//  - drive: differential steering. Each body is dragged towards a velocity
//    (v cos a, v sin a) and an angular velocity w by a pivot and a gear
//    joint to a control body, with v = (right + left) / 2 and
//    w = (right - left) / kInterwheelM from its wheel speeds and a its
//    heading when the speeds are set (once a tick, as ARGoS sets them before
//    its sub-steps). The joints correct velocity only (no position bias) and
//    push with at most kMaxForceN and turn with at most kMaxTorque, so a
//    robot that meets another pushes it, or is held by it, with a bounded
//    force. Wheel speeds are capped at +-kMaxWheelSpeedMps;
//  - walls: static segments round the arena, elasticity 0, friction 1;
//  - time: a step of dt runs kSubsteps Chipmunk steps of dt / kSubsteps
//    (ARGoS's default of 10 iterations a tick), with 10 solver iterations
//    and Chipmunk's default collision slop (0.1 m: bodies pressed together
//    may overlap by up to that much before the solver pushes them apart;
//    ARGoS keeps the same default).
//
// Determinism: Chipmunk is single-threaded here and its step is a fixed
// sequence of floating-point operations, so the same calls give the same
// positions on one machine and build. It calls the C library's cos, sin and
// atan2, whose last bits may differ between C libraries, so unlike the disc
// model under run.math = portable its results are pinned to this platform
// (the golden test says which).
//
// Not thread-safe; one FootbotWorld per run.

#include <cstdint>
#include <memory>
#include <vector>

namespace waggle::world {

class FootbotWorld {
 public:
  static constexpr double kRadiusM = 0.085036758;
  static constexpr double kInterwheelM = 0.14;
  static constexpr double kMassKg = 1.6;
  static constexpr double kMaxForceN = 15.0;
  static constexpr double kMaxTorque = 150.0;
  static constexpr double kMaxWheelSpeedMps = 0.10;
  static constexpr int kSubsteps = 10;
  static constexpr double kCollisionSlopM = 0.1;

  // Debian's Chipmunk is a debug build that prints a banner on standard
  // output when the process makes its first space, which would land in
  // waggle's tables and JSON. This makes that first space with standard
  // output pointed at /dev/null, once per process; the constructor calls it,
  // and the command line calls it at start, before any thread runs.
  static void silence_engine_banner();

  // An arena of width_m x height_m with walls on its four sides.
  // REQUIRES: width_m, height_m > 2 * kRadiusM.
  FootbotWorld(double width_m, double height_m);
  ~FootbotWorld();
  FootbotWorld(const FootbotWorld&) = delete;
  FootbotWorld& operator=(const FootbotWorld&) = delete;

  // A robot at (x, y) facing heading_rad, at rest; returns its index (0, 1,
  // ...). Throws std::invalid_argument when its disc would leave the arena.
  int add_robot(double x_m, double y_m, double heading_rad);
  int size() const { return static_cast<int>(robots_.size()); }

  // The wheel speeds robot i drives with from the next step on, each capped
  // at +-kMaxWheelSpeedMps; (0, 0) holds it where it stands (with at most
  // kMaxForceN against a push).
  void set_wheels(int i, double left_mps, double right_mps);

  // Advances time by dt_s (> 0) in kSubsteps Chipmunk steps.
  void step(double dt_s);

  double x(int i) const;
  double y(int i) const;
  double heading(int i) const;  // in (-pi, pi]

  // The deepest overlap of two robot discs, or of a disc and a wall, now
  // (m; 0 when nothing overlaps).
  double deepest_overlap() const;

 private:
  struct Space;
  struct Robot {
    void* body = nullptr;     // cpBody*
    void* control = nullptr;  // cpBody* (kinematic): the velocity it is dragged to
    double left_mps = 0.0, right_mps = 0.0;
  };
  void apply_wheels(Robot& r);

  double width_m_, height_m_;
  std::unique_ptr<Space> space_;
  std::vector<Robot> robots_;
};

}  // namespace waggle::world
