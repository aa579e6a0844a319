#include "world/footbot_physics.h"

#include <chipmunk/chipmunk.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace waggle::world {

// The Chipmunk space and everything added to it, freed together.
struct FootbotWorld::Space {
  cpSpace* space = nullptr;
  std::vector<cpShape*> shapes;
  std::vector<cpConstraint*> constraints;
  std::vector<cpBody*> bodies;

  Space() : space(cpSpaceNew()) {}
  ~Space() {
    for (cpConstraint* c : constraints) {
      cpSpaceRemoveConstraint(space, c);
      cpConstraintFree(c);
    }
    for (cpShape* s : shapes) {
      cpSpaceRemoveShape(space, s);
      cpShapeFree(s);
    }
    for (cpBody* b : bodies) {
      cpSpaceRemoveBody(space, b);
      cpBodyFree(b);
    }
    cpSpaceFree(space);
  }
  Space(const Space&) = delete;
  Space& operator=(const Space&) = delete;

  cpShape* add(cpShape* s) {
    shapes.push_back(cpSpaceAddShape(space, s));
    return s;
  }
  cpConstraint* add(cpConstraint* c) {
    constraints.push_back(cpSpaceAddConstraint(space, c));
    return c;
  }
  cpBody* add(cpBody* b) {
    bodies.push_back(cpSpaceAddBody(space, b));
    return b;
  }
};

namespace {

cpBody* as_body(void* p) { return static_cast<cpBody*>(p); }

double clamp_speed(double v) {
  if (!(v == v)) return 0.0;  // NaN: no drive
  return std::clamp(v, -FootbotWorld::kMaxWheelSpeedMps, FootbotWorld::kMaxWheelSpeedMps);
}

}  // namespace

void FootbotWorld::silence_engine_banner() {
  static std::once_flag once;
  std::call_once(once, [] {
    std::fflush(stdout);
    const int saved = ::dup(STDOUT_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved >= 0 && null >= 0) ::dup2(null, STDOUT_FILENO);
    cpSpaceFree(cpSpaceNew());
    std::fflush(stdout);
    if (saved >= 0 && null >= 0) ::dup2(saved, STDOUT_FILENO);
    if (null >= 0) ::close(null);
    if (saved >= 0) ::close(saved);
  });
}

FootbotWorld::FootbotWorld(double width_m, double height_m)
    : width_m_(width_m), height_m_(height_m), space_((silence_engine_banner(), std::make_unique<Space>())) {
  if (!(width_m > 2 * kRadiusM) || !(height_m > 2 * kRadiusM)) {
    throw std::invalid_argument("FootbotWorld: the arena must be wider and higher than a foot-bot");
  }
  cpSpace* s = space_->space;
  cpSpaceSetIterations(s, 10);
  cpSpaceSetCollisionSlop(s, kCollisionSlopM);
  cpSpaceSetGravity(s, cpvzero);
  cpBody* ground = cpSpaceGetStaticBody(s);
  const cpVect corners[] = {cpv(0, 0), cpv(width_m, 0), cpv(width_m, height_m), cpv(0, height_m)};
  for (int k = 0; k < 4; ++k) {
    cpShape* wall = space_->add(cpSegmentShapeNew(ground, corners[k], corners[(k + 1) % 4], 0.0));
    cpShapeSetElasticity(wall, 0.0);
    cpShapeSetFriction(wall, 1.0);
  }
}

FootbotWorld::~FootbotWorld() = default;

int FootbotWorld::add_robot(double x_m, double y_m, double heading_rad) {
  if (!(x_m >= kRadiusM && x_m <= width_m_ - kRadiusM && y_m >= kRadiusM && y_m <= height_m_ - kRadiusM)) {
    throw std::invalid_argument("FootbotWorld: a robot at (" + std::to_string(x_m) + ", " + std::to_string(y_m) +
                                ") would stick out of the arena");
  }
  Robot r;
  cpBody* body = space_->add(cpBodyNew(kMassKg, cpMomentForCircle(kMassKg, 0.0, 2.0 * kRadiusM, cpvzero)));
  cpBodySetPosition(body, cpv(x_m, y_m));
  cpBodySetAngle(body, heading_rad);
  cpShape* disc = space_->add(cpCircleShapeNew(body, kRadiusM, cpvzero));
  cpShapeSetElasticity(disc, 0.0);
  cpShapeSetFriction(disc, 0.7);
  cpBody* control = space_->add(cpBodyNewKinematic());
  cpBodySetPosition(control, cpv(x_m, y_m));
  cpConstraint* pivot = space_->add(cpPivotJointNew2(body, control, cpvzero, cpvzero));
  cpConstraintSetMaxBias(pivot, 0.0);  // velocity only, no position correction
  cpConstraintSetMaxForce(pivot, kMaxForceN);
  cpConstraint* gear = space_->add(cpGearJointNew(body, control, 0.0, 1.0));
  cpConstraintSetMaxBias(gear, 0.0);
  cpConstraintSetMaxForce(gear, kMaxTorque);
  r.body = body;
  r.control = control;
  robots_.push_back(r);
  return size() - 1;
}

void FootbotWorld::set_wheels(int i, double left_mps, double right_mps) {
  Robot& r = robots_.at(static_cast<std::size_t>(i));
  r.left_mps = clamp_speed(left_mps);
  r.right_mps = clamp_speed(right_mps);
}

void FootbotWorld::apply_wheels(Robot& r) {
  cpBody* control = as_body(r.control);
  const double w = (r.right_mps - r.left_mps) / kInterwheelM;
  const double v = 0.5 * (r.right_mps + r.left_mps);
  const double a = cpBodyGetAngle(as_body(r.body));
  cpBodySetAngularVelocity(control, w);
  cpBodySetVelocity(control, cpv(v * std::cos(a), v * std::sin(a)));
}

void FootbotWorld::step(double dt_s) {
  if (!(dt_s > 0.0)) throw std::invalid_argument("FootbotWorld::step: dt must be > 0");
  for (Robot& r : robots_) apply_wheels(r);
  const double h = dt_s / kSubsteps;
  for (int k = 0; k < kSubsteps; ++k) cpSpaceStep(space_->space, h);
}

double FootbotWorld::x(int i) const { return cpBodyGetPosition(as_body(robots_.at(static_cast<std::size_t>(i)).body)).x; }
double FootbotWorld::y(int i) const { return cpBodyGetPosition(as_body(robots_.at(static_cast<std::size_t>(i)).body)).y; }

double FootbotWorld::heading(int i) const {
  double a = std::remainder(cpBodyGetAngle(as_body(robots_.at(static_cast<std::size_t>(i)).body)),
                            2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

double FootbotWorld::deepest_overlap() const {
  // Every pair: for tests and diagnostics, not for the run's inner loop.
  double deepest = 0.0;
  for (int i = 0; i < size(); ++i) {
    const double xi = x(i), yi = y(i);
    deepest = std::max({deepest, kRadiusM - xi, xi + kRadiusM - width_m_, kRadiusM - yi, yi + kRadiusM - height_m_});
    for (int j = i + 1; j < size(); ++j) {
      deepest = std::max(deepest, 2.0 * kRadiusM - std::hypot(x(j) - xi, y(j) - yi));
    }
  }
  return deepest;
}

}  // namespace waggle::world
