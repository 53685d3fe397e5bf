#pragma once
// A sensor as one unit (src/core/sensors/<name>.cpp): its world-file name, its rate, how it reads
// one robot's state into SensorReading and how that reading fills the sensor message. World
// updates and the server publishes every carried sensor through this registry
// (docs/adding-a-sensor.md).
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "arena/core/ranger.h"
#include "arena/core/rng.h"
#include "arena/core/sensors.h"
#include "arena/core/world.h"
#include "arena/core/world_def.h"
#include "arena/protocol/messages.h"

namespace arena {

/// What the units read in one sensing pass: the world's state after the physics of the tick.
struct SensorContext {
  const WorldDef& def;
  const Ranger& ranger;                  ///< robot squares set when a carried ranging unit is due
  std::span<RobotState> robots;          ///< a unit writes only each robot's reading
  std::span<const int> order;            ///< the robots to read, in the order to read them
  std::span<const RangeTarget> squares;  ///< each robot's square with Box2D's rotation
  std::span<Rng> noise;                  ///< each robot's noise generator
  std::vector<int>& nearby;              ///< scratch for Ranger::Nearby
  int home_zone = -1, goal_zone = -1;    ///< zone indices, or -1
  double position_sigma_m = 0.0;         ///< per-axis noise of the position estimate
};

/// One sensor: a name, a rate, a reading and its wire fields.
struct SensorUnit {
  SensorId id;
  std::string_view name;  ///< the world file's spelling
  int period_ticks = 1;   ///< reads at the ticks divisible by this (1: every tick, 10 Hz)
  bool ranges = false;    ///< casts rays against robots: the ranger needs this tick's squares
  double range_m = 0.0;   ///< of a ranging unit: robots farther than this (plus a square's reach) are not seen
  /// The reading's "new this tick" flag, or nullptr for a sensor that reads every tick.
  bool SensorReading::*fresh = nullptr;
  /// Reads every robot of ctx.order; robot i's noise, if any, comes from ctx.noise[i] only.
  void (*update)(const SensorContext& ctx) = nullptr;
  /// Copies the reading into the sensor message's fields.
  void (*publish)(const SensorReading& s, protocol::Sensor& m) = nullptr;
};

/// A unit's update from its reading of one robot, inlined into the loop over the robots.
template <void (*Read)(const SensorContext& ctx, int robot, SensorReading& s)>
void EachRobot(const SensorContext& ctx) {
  for (const int i : ctx.order) Read(ctx, i, ctx.robots[i].reading);
}

/// Every sensor, in SensorId order: the order a robot's units read (and draw their noise).
std::span<const SensorUnit* const> SensorUnits();

/// The sensor of a world file's name, or nullptr.
const SensorUnit* FindSensor(std::string_view name);

/// The sensor names, comma separated, for messages.
std::string SensorNames();

/// Fills the message fields of the sensors in `carry` that read at the reading's tick.
void PublishReading(const SensorSet& carry, const SensorReading& s, protocol::Sensor& m);

}  // namespace arena
