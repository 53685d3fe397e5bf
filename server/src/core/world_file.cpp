// The world file (YAML): every key documented in README.md, an unknown key is an error.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "arena/core/error.h"
#include "arena/core/sensor_unit.h"
#include "arena/core/world_def.h"

namespace arena {

int EffectiveSubsteps(const PhysicsDef& physics, double max_speed_mps) {
  if (physics.substeps > 0) return physics.substeps;
  return std::max(1, int(std::ceil(max_speed_mps * physics.tick_s / physics.max_step_m - 1e-9)));
}

int EffectiveThreads(const PhysicsDef& physics, int robots) {
  // a count the world file asks for is taken as it is (so that tests can split a few robots)
  if (physics.threads > 0) return std::clamp(physics.threads, 1, std::max(robots, 1));
  const int cores = std::clamp(int(std::thread::hardware_concurrency()), 1, PhysicsDef::kMaxThreads);
  return std::clamp(robots / PhysicsDef::kRobotsPerThread, 1, cores);
}

int WorldDef::ZoneIndex(const std::string& name) const {
  for (size_t i = 0; i < zones.size(); ++i)
    if (zones[i].name == name) return int(i);
  return -1;
}

namespace {

// reads one YAML mapping, rejecting keys it does not know and naming the path in errors
class Section {
 public:
  Section(const YAML::Node& node, std::string path, const std::string& source, std::set<std::string> keys)
      : node_(node), path_(std::move(path)), source_(source) {
    if (!node_.IsMap()) Fail("expected a mapping");
    for (const auto& kv : node_) {
      const std::string line = " (line " + std::to_string(kv.first.Mark().line + 1) + ")";
      if (!kv.first.IsScalar()) Fail("a key that is not a name" + line);
      const std::string key = kv.first.Scalar();
      if (!keys.count(key)) throw LoadError(source_, "unknown key '" + Join(key) + "'" + line);
    }
  }

  bool Has(const char* key) const { return bool(node_[key]); }
  YAML::Node Node(const char* key) const { return node_[key]; }
  std::string Join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  template <typename T>
  T Get(const char* key, T fallback) const {
    if (!node_[key]) return fallback;
    return As<T>(node_[key], Join(key));
  }

  template <typename T>
  T As(const YAML::Node& n, const std::string& where) const {
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      throw LoadError(
          source_, "key '" + where + "' (line " + std::to_string(n.Mark().line + 1) + "): expected " + TypeName<T>());
    }
  }

  double Number(const char* key, double fallback, double lo, double hi) const {
    const double v = Get<double>(key, fallback);
    if (!(v >= lo && v <= hi))
      throw LoadError(source_, "key '" + Join(key) + "': " + std::to_string(v) + " is outside [" + std::to_string(lo) +
                                   ", " + std::to_string(hi) + "]");
    return v;
  }

  Vec2 Point(const YAML::Node& n, const std::string& where) const {
    if (!n.IsSequence() || n.size() != 2) Fail(where, "expected [x, y] in metres");
    const Vec2 p(As<double>(n[0], where), As<double>(n[1], where));
    if (!p.allFinite()) Fail(where, "expected finite [x, y] in metres");
    return p;
  }

  [[noreturn]] void Fail(const std::string& problem) const { Fail(path_, problem); }
  [[noreturn]] void Fail(const std::string& where, const std::string& problem) const {
    throw LoadError(source_, (where.empty() ? "" : "key '" + where + "': ") + problem);
  }

 private:
  template <typename T>
  static std::string TypeName() {
    if constexpr (std::is_same_v<T, bool>) return "true or false";
    if constexpr (std::is_integral_v<T>) return "an integer";
    if constexpr (std::is_floating_point_v<T>) return "a number";
    return "a string";
  }
  YAML::Node node_;
  std::string path_;
  const std::string& source_;
};

OccupancyGrid ParseMap(const Section& s, const std::filesystem::path& base_dir, const std::string& source) {
  const int forms = s.Has("image") + s.Has("ros") + s.Has("ascii");
  if (forms != 1) s.Fail("map", "give exactly one of 'image', 'ros' or 'ascii'");
  auto resolve = [&](const std::string& p) {
    const std::filesystem::path path(p);
    return path.is_absolute() ? path : base_dir / path;
  };
  if (s.Has("ros")) {
    if (s.Has("resolution_m") || s.Has("origin_m") || s.Has("negate"))
      s.Fail("map", "with 'ros' the resolution, origin and negate come from the ROS YAML");
    return LoadRosMap(resolve(s.Get<std::string>("ros", "")));
  }
  const double resolution = s.Number("resolution_m", 0.1, 1e-4, 100.0);
  const Vec2 origin = s.Has("origin_m") ? s.Point(s.Node("origin_m"), "map.origin_m") : Vec2::Zero();
  if (s.Has("ascii")) {
    try {
      return GridFromAscii(s.Get<std::string>("ascii", ""), resolution, origin);
    } catch (const LoadError& e) {
      s.Fail("map.ascii", e.problem());
    }
  }
  BitmapDef def;
  def.image = resolve(s.Get<std::string>("image", ""));
  def.resolution_m = resolution;
  def.origin_m = origin;
  def.negate = s.Get<bool>("negate", false);
  def.occupied_thresh = def.free_thresh = 0.5;  // plain bitmaps: black or white, split at mid-grey
  (void)source;
  return LoadBitmap(def);
}

SensorSet ParseSensors(const YAML::Node& n, const Section& parent) {
  if (!n.IsSequence()) parent.Fail("robots.sensors", "expected a list of sensor names");
  SensorSet set;
  for (const auto& item : n) {
    const std::string name = parent.As<std::string>(item, "robots.sensors");
    const SensorUnit* unit = FindSensor(name);
    if (!unit) parent.Fail("robots.sensors", "unknown sensor '" + name + "' (" + SensorNames() + ")");
    set.Set(unit->id, true);
  }
  return set;
}

FailuresDef ParseFailures(const YAML::Node& node, const std::string& source) {
  const Section f(node, "failures", source, {"schedule", "mean_time_to_failure_s", "repair_after_s"});
  FailuresDef def;
  def.mean_time_to_failure_s = f.Number("mean_time_to_failure_s", 0.0, 0.0, 1e9);
  def.repair_after_s = f.Number("repair_after_s", 0.0, 0.0, 1e9);
  if (!f.Has("schedule")) return def;
  const YAML::Node schedule = f.Node("schedule");
  if (!schedule.IsSequence()) f.Fail("failures.schedule", "expected a list of {time_s, robots or fraction}");
  for (size_t i = 0; i < schedule.size(); ++i) {
    const std::string where = "failures.schedule[" + std::to_string(i) + "]";
    const Section e(schedule[i], where, source, {"time_s", "robots", "fraction", "spread_s"});
    if (!e.Has("time_s") || e.Has("robots") == e.Has("fraction"))
      e.Fail(where, "needs time_s and one of robots, fraction");
    FailureEventDef event;
    event.time_s = e.Number("time_s", 0.0, 0.0, 1e9);
    event.fraction = e.Number("fraction", 0.0, 0.0, 1.0);
    event.spread_s = e.Number("spread_s", 0.0, 0.0, 1e9);
    if (e.Has("robots")) {
      const YAML::Node ids = e.Node("robots");
      if (!ids.IsSequence()) e.Fail(where + ".robots", "expected a list of robot ids");
      for (const auto& id : ids) event.robots.push_back(e.As<int>(id, where + ".robots"));
    }
    def.schedule.push_back(std::move(event));
  }
  return def;
}

std::vector<MapEventDef> ParseMapEvents(const YAML::Node& events, const std::string& source) {
  if (!events.IsSequence())
    throw LoadError(source, "key 'map_events': expected a list of {time_s, min_m, max_m, occupied}");
  std::vector<MapEventDef> out;
  for (size_t i = 0; i < events.size(); ++i) {
    const std::string where = "map_events[" + std::to_string(i) + "]";
    const Section e(events[i], where, source, {"time_s", "min_m", "max_m", "occupied"});
    if (!e.Has("time_s") || !e.Has("min_m") || !e.Has("max_m")) e.Fail(where, "needs time_s, min_m and max_m");
    out.push_back({e.Number("time_s", 0.0, 0.0, 1e9),
                   {e.Point(e.Node("min_m"), where + ".min_m"), e.Point(e.Node("max_m"), where + ".max_m")},
                   e.Get<bool>("occupied", true)});
  }
  return out;
}

RadioDef ParseRadio(const YAML::Node& node, const std::string& source) {
  const Section r(node, "radio", source, {"loss", "range_m", "latency_ticks"});
  RadioDef def;
  def.loss = r.Number("loss", 0.0, 0.0, 1.0);
  def.range_m = r.Number("range_m", 0.0, 0.0, 1e9);
  def.latency_ticks = int(r.Number("latency_ticks", 0, 0, kMaxRadioLatencyTicks));
  return def;
}

// the sections a command line may replace (--failures, --map-events, --radio)
constexpr const char* kOverridable[] = {"failures", "map_events", "radio"};

void ParseOverridable(WorldDef& def, const std::string& key, const YAML::Node& node, const std::string& source) {
  if (key == "failures")
    def.failures = ParseFailures(node, source);
  else if (key == "map_events")
    def.map_events = ParseMapEvents(node, source);
  else
    def.radio = ParseRadio(node, source);
}

}  // namespace

void OverrideWorldSection(WorldDef& def, const std::string& key, const std::string& yaml_text) {
  if (std::none_of(std::begin(kOverridable), std::end(kOverridable), [&](const char* k) { return key == k; }))
    throw LoadError(def.source, "key '" + key + "' cannot be overridden (failures, map_events, radio)");
  const std::string source = def.source + " (--" + key + ")";
  YAML::Node node;
  try {
    node = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw LoadError(source, std::string("invalid YAML: ") + e.what());
  }
  ParseOverridable(def, key, node, source);
  ValidateWorld(def);
}

WorldDef ParseWorld(const std::string& yaml_text, const std::filesystem::path& base_dir, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw LoadError(source, std::string("invalid YAML: ") + e.what());
  }
  WorldDef def;
  def.source = source;
  const Section top(
      root, "", source,
      {"map", "zones", "home_zone", "goal_zone", "robots", "noise", "physics", "failures", "map_events", "radio"});
  if (!top.Has("map")) top.Fail("missing key 'map'");
  def.grid =
      ParseMap(Section(top.Node("map"), "map", source, {"image", "ros", "ascii", "resolution_m", "origin_m", "negate"}),
               base_dir, source);

  if (top.Has("zones")) {
    const YAML::Node zones = top.Node("zones");
    if (!zones.IsSequence()) top.Fail("zones", "expected a list of {name, min_m, max_m}");
    for (size_t i = 0; i < zones.size(); ++i) {
      const std::string where = "zones[" + std::to_string(i) + "]";
      const Section z(zones[i], where, source, {"name", "min_m", "max_m"});
      if (!z.Has("name") || !z.Has("min_m") || !z.Has("max_m")) z.Fail(where, "needs name, min_m and max_m");
      ZoneDef zone{z.Get<std::string>("name", ""),
                   {z.Point(z.Node("min_m"), where + ".min_m"), z.Point(z.Node("max_m"), where + ".max_m")}};
      def.zones.push_back(zone);
    }
  }
  // a zone named explicitly must exist (a typo would leave the run without a task)
  auto zone_name = [&](const Section& s, const char* key, const std::string& fallback) {
    const std::string name = s.Get<std::string>(key, fallback);
    if (s.Has(key) && def.ZoneIndex(name) < 0) s.Fail(s.Join(key), "no zone named '" + name + "'");
    return name;
  };
  def.home_zone = zone_name(top, "home_zone", def.home_zone);
  def.goal_zone = zone_name(top, "goal_zone", def.goal_zone);

  if (top.Has("robots")) {
    const Section r(top.Node("robots"), "robots", source,
                    {"count", "start_zone", "poses", "footprint_m", "max_speed_mps", "max_turn_rate_radps", "sensors"});
    RobotsDef& rd = def.robots;
    if (r.Has("poses")) {
      const YAML::Node poses = r.Node("poses");
      if (!poses.IsSequence()) r.Fail("robots.poses", "expected a list of [x_m, y_m, heading_rad]");
      for (const auto& p : poses) {
        if (!p.IsSequence() || p.size() != 3) r.Fail("robots.poses", "expected [x_m, y_m, heading_rad]");
        rd.poses.emplace_back(r.As<double>(p[0], "robots.poses"), r.As<double>(p[1], "robots.poses"),
                              r.As<double>(p[2], "robots.poses"));
        if (!rd.poses.back().allFinite()) r.Fail("robots.poses", "expected finite [x_m, y_m, heading_rad]");
      }
      rd.count = int(rd.poses.size());
    }
    rd.count = r.Get<int>("count", rd.count);
    rd.start_zone = zone_name(r, "start_zone", rd.start_zone);
    rd.footprint_m = r.Number("footprint_m", rd.footprint_m, 0.05, 10.0);
    rd.max_speed_mps = r.Number("max_speed_mps", rd.max_speed_mps, 0.0, 100.0);
    rd.max_turn_rate_radps = r.Number("max_turn_rate_radps", rd.max_turn_rate_radps, 0.0, 100.0);
    if (r.Has("sensors")) rd.sensors = ParseSensors(r.Node("sensors"), r);
  }
  if (top.Has("noise")) {
    const Section n(top.Node("noise"), "noise", source,
                    {"position_variance_m2", "compass_stddev_rad", "drift_m_per_sqrt_m"});
    def.noise.position_variance_m2 = n.Number("position_variance_m2", 0.0, 0.0, 1e6);
    def.noise.compass_stddev_rad = n.Number("compass_stddev_rad", 0.0, 0.0, 10.0);
    def.noise.drift_m_per_sqrt_m = n.Number("drift_m_per_sqrt_m", 0.0, 0.0, 100.0);
  }
  if (top.Has("physics")) {
    const Section p(top.Node("physics"), "physics", source,
                    {"tick_s", "substeps", "max_step_m", "velocity_iterations", "position_iterations", "friction",
                     "threads", "free_kinematics"});
    PhysicsDef& pd = def.physics;
    pd.tick_s = p.Number("tick_s", pd.tick_s, 1e-3, 10.0);
    pd.substeps = int(p.Number("substeps", pd.substeps, 0, 1000));
    pd.max_step_m = p.Number("max_step_m", pd.max_step_m, 1e-3, 10.0);
    pd.velocity_iterations = int(p.Number("velocity_iterations", pd.velocity_iterations, 1, 100));
    pd.position_iterations = int(p.Number("position_iterations", pd.position_iterations, 0, 100));
    pd.friction = p.Number("friction", pd.friction, 0.0, 10.0);
    pd.threads = int(p.Number("threads", pd.threads, 0, 256));
    pd.free_kinematics = p.Get<bool>("free_kinematics", pd.free_kinematics);
  }
  for (const char* key : kOverridable)
    if (top.Has(key)) ParseOverridable(def, key, top.Node(key), source);
  ValidateWorld(def);
  return def;
}

WorldDef LoadWorldFile(const std::filesystem::path& path) {
  RequireRegularFile(path, "world file");
  std::ifstream in(path);
  if (!in) throw LoadError(path.string(), "world file not found or not readable");
  std::stringstream text;
  text << in.rdbuf();
  return ParseWorld(text.str(), path.parent_path(), path.string());
}

void ValidateWorld(const WorldDef& def) {
  const std::string& src = def.source;
  if (def.zones.size() > size_t(kMaxZones))
    throw LoadError(
        src, "key 'zones': " + std::to_string(def.zones.size()) + " zones, at most " + std::to_string(kMaxZones));
  if (def.grid.width <= 0 || def.grid.height <= 0) throw LoadError(src, "key 'map': the map has no cells");
  const Rect bounds = def.grid.Bounds();
  for (size_t i = 0; i < def.zones.size(); ++i) {
    const ZoneDef& z = def.zones[i];
    if (z.name.empty()) throw LoadError(src, "zones[" + std::to_string(i) + "]: empty name");
    if (def.ZoneIndex(z.name) != int(i)) throw LoadError(src, "zone name '" + z.name + "' is used twice");
    if (!(z.rect.min_m.x() < z.rect.max_m.x() && z.rect.min_m.y() < z.rect.max_m.y()))
      throw LoadError(src, "zone '" + z.name + "': min_m must be below and left of max_m");
    const double eps = 1e-6;
    if (z.rect.min_m.x() < bounds.min_m.x() - eps || z.rect.min_m.y() < bounds.min_m.y() - eps ||
        z.rect.max_m.x() > bounds.max_m.x() + eps || z.rect.max_m.y() > bounds.max_m.y() + eps)
      throw LoadError(src, "zone '" + z.name + "' lies outside the map");
  }
  const RobotsDef& r = def.robots;
  if (r.count < 0 || r.count > kMaxRobots)
    throw LoadError(
        src, "key 'robots.count': " + std::to_string(r.count) + " is outside [0, " + std::to_string(kMaxRobots) + "]");
  if (!r.poses.empty() && int(r.poses.size()) != r.count)
    throw LoadError(src, "key 'robots.count' (" + std::to_string(r.count) + ") does not match the " +
                             std::to_string(r.poses.size()) + " poses given");
  if (r.poses.empty() && r.count > 0 && def.ZoneIndex(r.start_zone) < 0)
    throw LoadError(src, "key 'robots.start_zone': no zone named '" + r.start_zone + "'");
  for (const auto& p : r.poses)
    if (!p.allFinite() || !bounds.Contains(p.head<2>()))
      throw LoadError(src, "key 'robots.poses': a pose lies outside the map");
  for (size_t i = 0; i < def.failures.schedule.size(); ++i)
    for (int id : def.failures.schedule[i].robots)
      if (id < 0 || id >= r.count)
        throw LoadError(src, "key 'failures.schedule[" + std::to_string(i) + "].robots': no robot " +
                                 std::to_string(id) + " (the world has " + std::to_string(r.count) + ")");
  for (size_t i = 0; i < def.map_events.size(); ++i) {
    const Rect& e = def.map_events[i].rect;
    const std::string key = "key 'map_events[" + std::to_string(i) + "]': ";
    if (!(e.min_m.x() < e.max_m.x() && e.min_m.y() < e.max_m.y()))
      throw LoadError(src, key + "min_m must be below and left of max_m");
    if (e.min_m.x() < bounds.min_m.x() - 1e-6 || e.min_m.y() < bounds.min_m.y() - 1e-6 ||
        e.max_m.x() > bounds.max_m.x() + 1e-6 || e.max_m.y() > bounds.max_m.y() + 1e-6)
      throw LoadError(src, key + "the rectangle lies outside the map");
  }
}

}  // namespace arena
