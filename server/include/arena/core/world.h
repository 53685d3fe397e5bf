#pragma once
// The simulation: robots as Box2D bodies in a bitmap world, stepped in fixed ticks.
// One tick, in this order (ARCHITECTURE.md): apply demands, step the physics substeps,
// update the sensors that are due, update zones and the transport task. The caller then
// publishes the readings. With many robots, those that no robot Box2D solves is in sight of
// are sensed while Box2D steps (they read the same either way). This is the only code that
// includes Box2D.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "arena/core/proximity_mask.h"
#include "arena/core/ranger.h"
#include "arena/core/rng.h"
#include "arena/core/sensors.h"
#include "arena/core/world_def.h"

class b2World;
class b2Body;
class b2ContactListener;

namespace arena {

struct SensorUnit;
struct FreeBody;
class FailureClock;
class MapEventQueue;
class WorkerPool;

/// Per-robot state of the run (what changes each tick).
struct RobotState {
  Vec2 position_m = Vec2::Zero();  ///< true position
  double angle_rad = 0.0;          ///< true heading
  double demand_speed_mps = 0.0;   ///< latest demand, clamped
  double demand_turn_radps = 0.0;
  bool stalled = false;  ///< touching a wall or robot at the end of the last tick
  bool loaded = false;   ///< carrying a unit from the goal
  bool broken = false;   ///< its controller failed: it stands still
  bool failed = false;   ///< the robot failed (world file `failures`): a fixed obstacle until repaired
  int deliveries = 0;
  double odometer_m = 0.0;          ///< distance travelled (drives odometric drift)
  Vec2 drift_m = Vec2::Zero();      ///< accumulated odometric drift of the position estimate
  double encoder_speed_mps = 0.0;   ///< forward speed over the last tick, as the wheel encoders measure it
  double encoder_turn_radps = 0.0;  ///< rotation speed over the last tick, likewise
  SensorReading reading;
};

/// Totals of the transport task (paper section 4).
struct TaskStats {
  int deliveries = 0;
  std::optional<double> first_goal_s;  ///< when the first robot reached the goal zone
  std::optional<int> first_goal_robot;
  int64_t stalled_robot_ticks = 0;  ///< robot-ticks spent touching something
};

/// Counts of the failures and map events of the run so far.
struct DisruptionStats {
  int failures = 0;    ///< robots that failed (each failure counted)
  int repairs = 0;     ///< failed robots repaired
  int map_events = 0;  ///< map events applied
};

/// Of the last tick's sensing: robots sensed while Box2D stepped, and of them those that a solved
/// robot came into sight of, sensed again after it (World::Step).
struct BesideBox2D {
  size_t sensed = 0;
  size_t sensed_again = 0;
};

/// Wall time of the phases of the last tick, for benchmarks.
struct StepTimes {
  /// demands applied and the Box2D substeps (with sensing beside Box2D, until Box2D is done:
  /// the sensing beside it is counted here)
  double physics_s = 0.0;
  double sensors_s = 0.0;  ///< encoders, drift, stall flags, sensor readings, task
};

class World {
 public:
  /// Builds the world; start poses and all noise come from `seed`. Throws LoadError when
  /// the robots cannot be placed.
  World(WorldDef def, uint64_t seed);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Sets the demand for a robot; clamped to its limits, a non-finite value is ignored, and so
  /// is any demand for a failed robot. Returns false when a value had to be clamped or was refused.
  bool SetDemand(int robot, double speed_mps, double turn_rate_radps);

  /// Marks a robot broken: it stops for the rest of the run.
  void SetBroken(int robot);

  /// Advances one tick.
  void Step();

  int64_t tick() const { return tick_; }
  double time_s() const { return tick_ * def_.physics.tick_s; }
  int robot_count() const { return int(robots_.size()); }
  /// Box2D steps per tick (the world file's count, or the automatic one).
  int substeps() const { return substeps_; }
  /// Threads reading the sensors (physics.threads resolved for this robot count).
  int threads() const { return int(nearby_.size()); }
  const RobotState& robot(int i) const { return robots_[i]; }
  const SensorReading& reading(int i) const { return robots_[i].reading; }
  const TaskStats& task() const { return task_; }
  const DisruptionStats& disruptions() const { return disruptions_; }
  /// Map events not yet applied (a closing one waits while a robot is in the way).
  size_t pending_map_events() const;
  const StepTimes& step_times() const { return step_times_; }
  const BesideBox2D& beside_box2d() const { return beside_box2d_; }
  /// free_robots()[i] = 1 where robot i could touch nothing in the last tick, so moved outside
  /// Box2D's solve (with physics.free_kinematics false: would have).
  std::span<const uint8_t> free_robots() const { return free_; }
  const WorldDef& def() const { return def_; }
  const Ranger& ranger() const { return *ranger_; }

  /// A hash of the whole state (poses, velocities, task, generators): equal hashes after
  /// the same ticks mean identical runs.
  uint64_t StateHash() const;

 private:
  void BuildPhysics();
  void BuildGround();
  void ApplyFailures();
  void ApplyMapEvents();
  void PlaceRobots(Rng& rng);
  void FindFree();                             // free_: the robots that can touch nothing in the coming tick
  size_t FreeRobotParts(size_t robots) const;  // threads for deciding and moving free robots
  void JoinSolve(int robot);                   // the robot's body enabled, with its motion of the free steps
  void LeaveSolve(int robot);                  // the robot's body disabled, its motion held in free_bodies_
  FreeBody MotionOf(int robot) const;
  void MoveFreeRobots(float dt);               // the free robots' substeps (outside Box2D) and measures
  void StepSolved(float dt, bool any_free);    // Box2D's substeps for the robots it solves
  void MeasureSolvedMotion();                  // MeasureMotion for the robots Box2D solves
  bool MeasureMotion(int robot);               // encoders, drift, stall flag (returned) after the step
  bool SensesBesideBox2D() const;              // whether this tick senses robots while Box2D steps
  double DueRange_m() const;                   // the longest range of the ranging units due, 0 if none
  void StepAndSense(float dt, bool any_free);  // Box2D beside the robots that cannot see a solved one
  void UpdateSensors();
  void StartReadings();
  void Sense(std::span<const int> order, int part);  // the due units, for these robots, on thread `part`
  void FinishReadings();
  void UpdateTask();

  WorldDef def_;
  // touching contacts per robot, counted as Box2D begins and ends them (the stall flags);
  // the listener outlives the b2World, which reports to it until destroyed
  std::vector<int> touching_;
  std::unique_ptr<b2ContactListener> touch_counter_;
  std::unique_ptr<b2World> physics_;
  std::vector<b2Body*> bodies_;
  // in_solve_[i]: robot i's body is enabled (Box2D solves it), else its motion is free_bodies_[i]
  std::vector<uint8_t> in_solve_;
  std::vector<FreeBody> free_bodies_;
  // a static body without fixtures, moved once per step with free robots: b2Body::SetTransform
  // raises Box2D's new-contacts flag (which makes b2World::Step look for contacts before
  // solving), as the free robots' own bodies did when their steps still moved them
  b2Body* new_contacts_flag_ = nullptr;
  b2Body* ground_ = nullptr;  // the map's static fixtures, rebuilt when a map event changes it
  std::unique_ptr<Ranger> ranger_;
  std::vector<RobotState> robots_;
  std::vector<Rng> noise_rng_;
  std::vector<RangeTarget> targets_;
  bool ranger_has_targets_ = false;  // the ranger's buckets hold targets_ as they are now
  std::vector<uint8_t> free_;
  // FindFree and MoveFreeRobots split over the sensing threads from this many robots per thread
  // on: a robot's test is cheap, and split at 128 per thread 300 robots ran 0.7x and 1,000 robots
  // 0.9-0.98x as fast (this and kBesideBox2DRobots as measured: bench/README.md, "Free bodies
  // outside Box2D")
  static constexpr size_t kFreeRobotsPerThread = 256;
  std::vector<std::vector<int>> nearby_;  // Ranger::Nearby scratch, one per sensing thread
  std::unique_ptr<WorkerPool> pool_;      // null with one sensing thread
  std::vector<int> visit_order_;
  // sensing beside Box2D's step (StepAndSense), from this many robots on: below it too few robots
  // are out of sight of the solved ones to repay the second wake-up of the sensing threads
  static constexpr size_t kBesideBox2DRobots = 512;
  static constexpr size_t kSenseRun = 32;  // robots a thread takes at a time while Box2D steps
  ProximityMask mask_;
  std::vector<int> ready_;        // the robots sensed while Box2D steps
  std::vector<Rng> ready_noise_;  // their generators before, for a robot that must read again
  std::vector<uint8_t> sensed_;
  std::chrono::steady_clock::time_point box2d_done_;
  BesideBox2D beside_box2d_;
  std::vector<const SensorUnit*> carried_;  // the units of def_.robots.sensors, in registry order
  int home_ = -1, goal_ = -1;
  int64_t tick_ = 0;
  int substeps_ = 1;
  TaskStats task_;
  StepTimes step_times_;
  // failures and map events: null when the world file has none (then nothing of them runs)
  std::unique_ptr<FailureClock> failures_;
  std::unique_ptr<MapEventQueue> map_events_;
  std::vector<int> fail_now_, repair_now_;
  DisruptionStats disruptions_;
};

}  // namespace arena
