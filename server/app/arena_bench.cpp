// arena-bench: speed of the core alone (no sockets), measured by Google Benchmark, printed as CSV rows
//   scenario,robots,substeps,ticks_per_s,real_time_factor,physics_ms_per_tick,sensors_ms_per_tick,free_fraction,map_robots
// on worlds like the easy map scaled to keep the density of 20 robots in 33.33 m square (with
// --map-robots M, the map of M robots for every count: robot count and map size apart).
// Scenario "paper": the sensors the paper's controllers use (pose, compass, speeds, sonar,
// regions, landmarks); "table1": all of Table 1 including the 361-beam laser; "physics": no
// sensors (Box2D alone, with robots that, sensing nothing, barely move). physics_ms_per_tick and
// sensors_ms_per_tick split each tick into its phases (World::step_times); free_fraction is the mean share of robots
// outside Box2D's solve (World::free_robots; --all-box2d: none). With --console, Google Benchmark's own
// table, which also shows us_per_robot_tick; --benchmark_* options are Google Benchmark's.
// With --accuracy it prints what fewer physics substeps cost in accuracy instead.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "arena/cli.h"
#include "arena/core/error.h"
#include "arena/core/map.h"
#include "arena/core/scenes.h"
#include "arena/core/world.h"
#include "wander.h"

namespace {

// one benchmark case: the robots wander for as many ticks as Google Benchmark asks
void Tick(benchmark::State& state, const arena::WorldDef& def, int map_robots) {
  arena::World world(def, 42);
  arena::Rng rng(5, 5);
  auto drive = [&] {
    for (int i = 0; i < world.robot_count(); ++i) {
      double v, w;
      arena::Wander(world.reading(i), rng, world.def().robots.max_speed_mps, v, w);
      world.SetDemand(i, v, w);
    }
    world.Step();
  };
  for (int i = 0; i < 5; ++i) drive();  // warm-up
  double physics_s = 0, sensors_s = 0, free = 0;
  for (auto _ : state) {
    drive();
    physics_s += world.step_times().physics_s;
    sensors_s += world.step_times().sensors_s;
    free += std::ranges::count(world.free_robots(), 1);
  }
  using C = benchmark::Counter;
  const double robots = world.robot_count();
  state.counters["robots"] = robots;
  state.counters["substeps"] = world.substeps();
  state.counters["ticks_per_s"] = C(1.0, C::kIsIterationInvariantRate);
  state.counters["real_time_factor"] = C(def.physics.tick_s, C::kIsIterationInvariantRate);
  state.counters["us_per_robot_tick"] = C(robots * 1e-6, C::kIsIterationInvariantRate | C::kInvert);
  state.counters["physics_ms_per_tick"] = C(1e3 * physics_s, C::kAvgIterations);
  state.counters["sensors_ms_per_tick"] = C(1e3 * sensors_s, C::kAvgIterations);
  state.counters["free_fraction"] = C(free / robots, C::kAvgIterations);
  state.counters["map_robots"] = map_robots;
}

// prints each case as one CSV row of the columns bench/run and bench/ab read
class CsvRows : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override {
    std::cout << "scenario,robots,substeps,ticks_per_s,real_time_factor,physics_ms_per_tick,sensors_ms_per_tick,"
                 "free_fraction,map_robots\n";
    return true;
  }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred) {
        std::cerr << run.benchmark_name() << ": " << run.error_message << "\n";
        continue;
      }
      const std::string name = run.benchmark_name();
      const auto& c = run.counters;
      std::cout << name.substr(0, name.find('/')) << "," << c.at("robots").value << "," << c.at("substeps").value << ","
                << c.at("ticks_per_s").value << "," << c.at("real_time_factor").value << ","
                << c.at("physics_ms_per_tick").value << "," << c.at("sensors_ms_per_tick").value << ","
                << c.at("free_fraction").value << "," << c.at("map_robots").value << std::endl;
    }
  }
};

// one robot driving a fixed arc in open space for 10 s: endpoint error against the exact
// circle; the deepest penetration of a robot driven head-on into a wall; and whether two
// robots driven head-on at each other at `speed` pass through one another
void Accuracy(int substeps, double speed) {
  using namespace arena;
  WorldDef def;
  def.grid.width = def.grid.height = 100;
  def.grid.resolution_m = 0.2;
  def.grid.cells.assign(100 * 100, 0);
  for (int y = 0; y < 100; ++y) def.grid.cells[y * 100 + 90] = 1;  // a wall at x = 18 m
  def.robots.count = 4;
  def.robots.poses = {Eigen::Vector3d(6, 10, 0), Eigen::Vector3d(14, 16, 0), Eigen::Vector3d(2, 4, 0),
                      Eigen::Vector3d(8, 4, M_PI)};
  def.robots.max_speed_mps = speed;
  def.physics.substeps = substeps;
  World world(def, 1);
  const double v = 1.0, w = 0.5;
  double penetration = 0;
  for (int t = 0; t < 100; ++t) {
    world.SetDemand(0, v, w);
    world.SetDemand(1, def.robots.max_speed_mps, 0.0);
    world.SetDemand(2, speed, 0.0);
    world.SetDemand(3, speed, 0.0);
    world.Step();
    penetration = std::max(penetration, world.robot(1).position_m.x() + 0.3 - 18.0);
  }
  const double T = world.time_s();
  const Vec2 exact(6 + v / w * std::sin(w * T), 10 + v / w * (1 - std::cos(w * T)));
  const double resting = std::max(0.0, world.robot(1).position_m.x() + 0.3 - 18.0);
  const bool tunnelled = world.robot(2).position_m.x() > world.robot(3).position_m.x();
  std::cout << "accuracy," << speed << "," << substeps << "," << (world.robot(0).position_m - exact).norm() << ","
            << std::max(0.0, penetration) << "," << resting << "," << tunnelled << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);  // takes the --benchmark_* options out of argv
  CLI::App app{"Benchmark the Arena core alone."};
  std::string map_path = "maps/easy.png", log_level = "info";
  double resolution = 0.1001, min_wall_s = 2.0;
  std::vector<int> robots = {20, 100, 1000, 10000};
  std::vector<std::string> scenarios = {"paper", "table1"};
  int substeps = arena::PhysicsDef{}.substeps, threads = arena::PhysicsDef{}.threads, map_robots = 0;
  bool accuracy = false, console = false, all_box2d = false;
  app.add_option("--map", map_path, "base bitmap (black = occupied)")->check(CLI::ExistingFile);
  app.add_option("--resolution", resolution, "metres per pixel of the base bitmap");
  app.add_option("--robots", robots, "robot counts")->delimiter(',')->check(CLI::PositiveNumber);
  app.add_option("--map-robots", map_robots,
                 "the map sized for this many robots, whatever the count (0: each count's own)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--scenarios", scenarios, "paper, table1 and/or physics")
      ->delimiter(',')
      ->check(CLI::IsMember({"paper", "table1", "physics"}));
  app.add_option("--substeps", substeps, "physics substeps per tick (0: auto)");
  app.add_option("--threads", threads, "sensing threads (0: one per core)");
  app.add_option("--min-seconds", min_wall_s, "minimum wall time per case");
  app.add_flag("--all-box2d", all_box2d, "Box2D solves every robot (physics.free_kinematics off)");
  app.add_flag("--accuracy", accuracy, "print accuracy versus substeps instead");
  app.add_flag("--console", console, "Google Benchmark's console table instead of CSV rows");
  arena::cli::AddStandardOptions(app, "arena-bench", log_level);
  CLI11_PARSE(app, argc, argv);
  arena::cli::StartLogging("arena-bench", log_level);

  if (accuracy) {
    std::cout
        << "scenario,max_speed_mps,substeps,arc_endpoint_error_m,wall_penetration_max_m,wall_penetration_resting_m,"
           "head_on_tunnelled\n";
    for (double speed : {1.6, 4.0})
      for (int s : {1, 2, 4, 10, 50}) Accuracy(s, speed);
    return 0;
  }
  arena::BitmapDef bitmap;
  bitmap.image = map_path;
  bitmap.resolution_m = resolution;
  bitmap.occupied_thresh = bitmap.free_thresh = 0.5;
  // the cases: a world each, which the map may fail to give
  try {
    const arena::OccupancyGrid base = arena::LoadBitmap(bitmap);
    for (const std::string& scenario : scenarios)
      for (int n : robots) {
        arena::WorldDef def = arena::ScaledWorld(base, n, 20, 42, map_robots);
        def.physics.substeps = substeps;
        def.physics.threads = threads;
        def.physics.free_kinematics = !all_box2d;
        def.robots.sensors.Set(arena::SensorId::kLaser, scenario == "table1");
        if (scenario == "physics") def.robots.sensors = arena::SensorSet();
        benchmark::RegisterBenchmark((scenario + "/" + std::to_string(n)).c_str(), Tick, def,
                                     map_robots ? map_robots : n)
            ->UseRealTime()
            ->MinTime(min_wall_s)
            ->Unit(benchmark::kMillisecond);
      }
  } catch (const arena::LoadError& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  CsvRows rows;
  if (console)
    benchmark::RunSpecifiedBenchmarks();
  else
    benchmark::RunSpecifiedBenchmarks(&rows);
  benchmark::Shutdown();
  return 0;
}
