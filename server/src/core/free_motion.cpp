#include "free_motion.h"

#include <math.h>  // sincosf (GNU)

#include <cmath>

namespace arena {

namespace {
// Box2D's contacts touch within the two polygons' skins (b2_polygonRadius each); the extra
// centimetre covers the float rounding of the wall and robot coordinates
constexpr double kTouch_m = 2 * b2_polygonRadius + 0.01;
}  // namespace

void FindFreeRobots(const Ranger& ranger, std::span<const RangeTarget> squares, std::span<const RobotState> robots,
                    const FreeMotionBounds& bounds, std::span<const int> order, std::span<uint8_t> free) {
  const double r = bounds.circumradius_m;
  for (size_t k = 0; k < order.size(); ++k) {
    const int i = order[k];
    if (k + 1 < order.size()) ranger.Prefetch(squares[order[k + 1]].center_m);  // the next robot's cell
    const RobotState& robot = robots[i];
    free[i] = 0;
    if (robot.failed) continue;
    const Vec2& c = squares[i].center_m;
    const double reach = robot.broken ? 0.0 : std::abs(robot.demand_speed_mps) * bounds.lead_s;
    if (ranger.WallWithin(c, r + reach + kTouch_m)) continue;
    free[i] = !ranger.TargetWithin(c, 2 * r + reach + bounds.solved_reach_m + kTouch_m, i);
  }
}

FreeBody Detach(const b2Body& body) {
  return {.xf = body.GetTransform(),
          .center = body.GetWorldCenter(),
          .angle = body.GetAngle(),
          .velocity = body.GetLinearVelocity(),
          .turn = body.GetAngularVelocity(),
          .local_center = body.GetLocalCenter()};
}

void Reattach(const FreeBody& motion, b2Body& body) {
  body.SetTransform(motion.xf.p, motion.angle);
  body.SetLinearVelocity(motion.velocity);
  body.SetAngularVelocity(motion.turn);
}

void StepAlone(FreeBody& body, float speed_mps, float turn_radps, float dt_s) {
  const b2Rot& q = body.xf.q;
  // b2Island::Solve adds the (zero) gravity and force terms and scales by the (unit) damping:
  // the sum turns a -0 into +0, which the state hash sees, so it is kept
  b2Vec2 v(speed_mps * q.c + 0.0f, speed_mps * q.s + 0.0f);
  float w = turn_radps + 0.0f;
  const b2Vec2 translation = dt_s * v;
  if (b2Dot(translation, translation) > b2_maxTranslationSquared) v *= b2_maxTranslation / translation.Length();
  const float rotation = dt_s * w;
  if (rotation * rotation > b2_maxRotationSquared) w *= b2_maxRotation / b2Abs(rotation);
  b2Vec2 c = body.center;
  c += dt_s * v;
  float a = body.angle;
  a += dt_s * w;
  // b2Body::SetTransform(c, a): b2Rot::Set, which Box2D's library compiles to one sincosf (so
  // called by name here, the same at every optimization level), then the sweep from the transform
  sincosf(a, &body.xf.q.s, &body.xf.q.c);
  body.xf.p = c;
  body.center = b2Mul(body.xf, body.local_center);
  body.angle = a;
  body.velocity = v;
  body.turn = w;
}

}  // namespace arena
