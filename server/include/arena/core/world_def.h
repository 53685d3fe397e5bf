#pragma once
// The loaded, never-changing description of a world (map, zones, robots, sensors, noise,
// physics), kept apart from the per-tick state in World as MuJoCo splits mjModel from mjData.
// Every field's unit is in its name or comment; defaults are the documented defaults of the
// world file (see maps/README.md and docs in README.md).
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "arena/core/geometry.h"
#include "arena/core/map.h"
#include "arena/protocol/constants.h"

namespace arena {

/// The sensors of the paper's Table 1 plus the landmark sensor of section 5.1; each is a unit
/// of src/core/sensors/ (sensor_unit.h), named in world files as its unit's name says.
enum class SensorId : uint8_t { kPosition, kCompass, kOdometry, kSonar, kLaser, kRegions, kLandmarks };
inline constexpr int kSensorCount = 7;

/// Which sensors a robot carries: named flags, none unless named, so that a new sensor is off
/// wherever a set does not name it.
class SensorSet {
 public:
  /// The empty set.
  constexpr SensorSet() = default;
  /// The named sensors.
  constexpr SensorSet(std::initializer_list<SensorId> ids) {
    for (SensorId id : ids) Set(id, true);
  }
  /// The world file's default: every sensor but the laser.
  static constexpr SensorSet Default() {
    return {SensorId::kPosition, SensorId::kCompass, SensorId::kOdometry,
            SensorId::kSonar,    SensorId::kRegions, SensorId::kLandmarks};
  }
  /// Whether the set holds `id`.
  constexpr bool Has(SensorId id) const { return (bits_ >> unsigned(id)) & 1u; }
  /// Adds (`on`) or removes `id`.
  constexpr void Set(SensorId id, bool on) { bits_ = on ? bits_ | Bit(id) : bits_ & ~Bit(id); }
  friend constexpr bool operator==(SensorSet, SensorSet) = default;

 private:
  static constexpr uint32_t Bit(SensorId id) { return uint32_t(1) << unsigned(id); }
  uint32_t bits_ = 0;
};

/// A named rectangle; region detector i reads zone i.
struct ZoneDef {
  std::string name;
  Rect rect;
};

/// Localization noise: section 6.1 of the paper, plus odometric drift beyond it.
struct NoiseDef {
  /// Variance of the zero-mean Gaussian added independently to each of x and y of every
  /// reported position, m^2 (the paper's "variance 0, 1, 2, 4 and 8 m"): sigma = sqrt(value) m.
  double position_variance_m2 = 0.0;
  /// Standard deviation of zero-mean Gaussian noise on every compass reading, rad.
  double compass_stddev_rad = 0.0;
  /// Odometric drift: a random-walk bias on the reported position whose variance grows by
  /// drift^2 per metre travelled, i.e. sigma = drift * sqrt(distance), in m per sqrt(m).
  double drift_m_per_sqrt_m = 0.0;
};

/// How the robots are built and where they start.
struct RobotsDef {
  int count = 10;                   ///< number of robots
  std::string start_zone = "home";  ///< zone where random start poses are drawn
  /// Explicit start poses (x_m, y_m, heading_rad); when set, count must match.
  std::vector<Eigen::Vector3d> poses;
  double footprint_m = 0.6;            ///< side of the square robot, metres (paper 5.2.1)
  double max_speed_mps = 1.6;          ///< Pioneer 2-DX top speed, m/s
  double max_turn_rate_radps = 5.236;  ///< Pioneer 2-DX top turn rate (300 deg/s), rad/s
  SensorSet sensors = SensorSet::Default();
};

/// Fixed-step physics settings: the first lever on speed versus accuracy.
struct PhysicsDef {
  double tick_s = protocol::kTick_s;  ///< one sensor/demand tick: the paper's 10 Hz
  /// Box2D steps per tick (each tick_s / substeps long); 0 = auto: the fewest that keep a
  /// robot at top speed within max_step_m per step.
  int substeps = 0;
  double max_step_m = 0.2;      ///< auto substeps: farthest a robot may travel in one step, metres
  int velocity_iterations = 4;  ///< Box2D velocity solver iterations per step
  int position_iterations = 2;  ///< Box2D position solver iterations per step
  double friction = 0.8;        ///< robot-wall and robot-robot Coulomb friction
  /// Threads that read the sensors (ours: the readings are the same for any count); 0 = auto:
  /// one per hardware thread, at most kMaxThreads, and one per kRobotsPerThread robots.
  int threads = 0;
  /// Box2D only where contacts are (ours): a robot that can touch nothing in the coming tick
  /// leaves Box2D's solve and moves by Box2D's own integration of its demand (the same pose, bit
  /// for bit); false = Box2D solves every robot.
  bool free_kinematics = true;
  static constexpr int kMaxThreads = 8;
  static constexpr int kRobotsPerThread = 64;  // below this a thread's wake-up costs more than it saves
};

/// One entry of a failure schedule (ours, beyond the paper): the named robots, or a fraction of
/// the team drawn from the seed, fail at time_s (each drawn robot at a uniform time in
/// [time_s, time_s + spread_s]).
struct FailureEventDef {
  double time_s = 0.0;      ///< simulated seconds
  std::vector<int> robots;  ///< these robots fail
  double fraction = 0.0;    ///< or round(fraction * count) robots drawn from the seed
  double spread_s = 0.0;    ///< fraction: each drawn robot fails at a uniform time in [time_s, time_s + spread_s]
};

/// Robot failures (ours): a failed robot stops where it is and stays an obstacle until repaired.
struct FailuresDef {
  std::vector<FailureEventDef> schedule;
  /// Random failures: each working robot's time to failure is exponential with this mean, s; 0 = none.
  double mean_time_to_failure_s = 0.0;
  /// A failed robot works again this long after it failed, s; 0 = never.
  double repair_after_s = 0.0;
  bool any() const { return !schedule.empty() || mean_time_to_failure_s > 0.0; }
};

/// A timed change of the map (ours): the cells whose centres lie in rect become occupied or free.
struct MapEventDef {
  double time_s = 0.0;  ///< simulated seconds; applied at the first tick at or after it
  Rect rect;
  bool occupied = true;  ///< true: an obstacle appears (a door closes); false: the cells clear
};

/// The radio model of the crumb channel (ours); all off by default.
struct RadioDef {
  double loss = 0.0;      ///< probability that a receiver misses a datagram, independently per receiver
  double range_m = 0.0;   ///< receivers farther than this from the sender at the send time miss it; 0 = unlimited
  int latency_ticks = 0;  ///< ticks between the send and the delivery
  bool on() const { return loss > 0.0 || range_m > 0.0 || latency_ticks > 0; }
};
/// The sensing threads a world of `robots` robots uses (resolves "auto").
int EffectiveThreads(const PhysicsDef& physics, int robots);

/// The substep count a world runs with (resolves "auto").
int EffectiveSubsteps(const PhysicsDef& physics, double max_speed_mps);

struct WorldDef {
  std::string source;  ///< where it came from (a file path, or "inline"), for messages
  OccupancyGrid grid;
  std::vector<ZoneDef> zones;  ///< at most kMaxZones
  std::string home_zone = "home";
  std::string goal_zone = "goal";
  RobotsDef robots;
  NoiseDef noise;
  PhysicsDef physics;
  FailuresDef failures;
  std::vector<MapEventDef> map_events;  ///< in the order given; sorted by time when applied
  RadioDef radio;

  /// Index of a zone by name, or -1.
  int ZoneIndex(const std::string& name) const;
};

inline constexpr int kMaxZones = int(protocol::kRegionCount);  ///< region detector i reads zone i
inline constexpr int kMaxRobots = 100000;
inline constexpr int kMaxRadioLatencyTicks = 100;  ///< radio.latency_ticks: at most 10 s at the paper's tick

/// Parses a world file; relative paths resolve against its directory. Throws LoadError
/// naming the file, the key and the problem; an unknown key is an error.
WorldDef LoadWorldFile(const std::filesystem::path& path);

/// Parses world YAML text; `base_dir` resolves the map path, `source` names it in errors.
WorldDef ParseWorld(const std::string& yaml_text, const std::filesystem::path& base_dir,
                    const std::string& source = "inline");

/// Replaces one section of a loaded world (`failures`, `map_events` or `radio`) by its YAML text, as
/// the world file would give it, and checks the world again; throws LoadError.
void OverrideWorldSection(WorldDef& def, const std::string& key, const std::string& yaml_text);

/// Checks the cross-field rules (zones inside the map, robot count, limits); throws LoadError.
void ValidateWorld(const WorldDef& def);

}  // namespace arena
