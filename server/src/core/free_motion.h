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

/// One Box2D step of `dt_s` for a body Box2D does not solve: its velocity set from its heading
/// (as World::Step sets a solved body's), then b2Island::Solve's arithmetic for a body alone in
/// its island, without gravity, forces, damping or sleep. Pose and velocity come out bit for bit
/// as Box2D's (test: FreeMotion.*).
void StepAlone(b2Body& body, float speed_mps, float turn_radps, float dt_s);

}  // namespace arena
