#pragma once
// Box2D only where contacts are. Box2D finds touching contacts once per step, from the poses at
// the step's start, and solves a body without one as an island of its own: it moves by its
// velocity alone. So a robot that can touch nothing (wall or robot) at the start of any step of
// the coming tick moves exactly as Box2D would move it. Such a robot leaves Box2D's solve (its
// body disabled: no broad-phase proxy, no contacts) and StepAlone applies Box2D's own arithmetic.
#include <box2d/box2d.h>

#include <cstdint>
#include <span>
#include <vector>

#include "arena/core/ranger.h"
#include "arena/core/world.h"

namespace arena {

/// What a robot may reach in the coming tick, for FindFreeRobots.
struct FreeMotionBounds {
  double circumradius_m = 0;  ///< of a robot's square
  /// from the tick's start to the start of its last step: tick_s * (substeps - 1) / substeps
  double lead_s = 0;
  /// farthest a robot that Box2D solves may move in lead_s (pushes included)
  double solved_reach_m = 0;
};

/// free[i] = 1 for each robot i of `order` that, at squares[i] and moving by its demand, can touch
/// no wall and no robot at the start of any step of the coming tick, else 0; never 1 for a failed
/// robot (a static obstacle, which Box2D keeps). The ranger must hold the same squares as targets
/// (SetTargets). Each robot's answer depends on nothing but the ranger and itself, so parts of the
/// order may be decided on different threads.
void FindFreeRobots(const Ranger& ranger, std::span<const RangeTarget> squares, std::span<const RobotState> robots,
                    const FreeMotionBounds& bounds, std::span<const int> order, std::span<uint8_t> free);

/// A body's motion as Box2D keeps it, held here while the robot is outside Box2D's solve: a free
/// robot's steps read and write these floats, never its b2Body (at 10,000 robots the bodies and
/// their fixtures, visited in space order, missed the cache on every step), and the body is
/// brought up to date when the robot rejoins the solve.
struct FreeBody {
  b2Transform xf;                     ///< b2Body::GetTransform
  b2Vec2 center = b2Vec2_zero;        ///< b2Body::GetWorldCenter
  float angle = 0.0f;                 ///< b2Body::GetAngle
  b2Vec2 velocity = b2Vec2_zero;      ///< b2Body::GetLinearVelocity
  float turn = 0.0f;                  ///< b2Body::GetAngularVelocity
  b2Vec2 local_center = b2Vec2_zero;  ///< b2Body::GetLocalCenter
};

/// The body's motion, copied.
FreeBody Detach(const b2Body& body);

/// Sets the body's motion to `motion` (b2Body::SetTransform and the velocities): the state it
/// would have had, had it taken the same steps itself.
void Reattach(const FreeBody& motion, b2Body& body);

/// One Box2D step of `dt_s` for a body Box2D does not solve: its velocity set from its heading
/// (as World::Step sets a solved body's), then b2Island::Solve's arithmetic for a body alone in
/// its island, without gravity, forces, damping or sleep, and b2Body::SetTransform's. Pose and
/// velocity come out bit for bit as Box2D's (test: FreeMotion.*).
void StepAlone(FreeBody& body, float speed_mps, float turn_radps, float dt_s);

}  // namespace arena
