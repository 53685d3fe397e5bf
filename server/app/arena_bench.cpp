// arena-bench: speed of the core alone (no sockets), as CSV rows
//   scenario,robots,substeps,ticks_per_s,real_time_factor,physics_ms_per_tick,sensors_ms_per_tick
// on worlds like the easy map scaled to keep the density of 20 robots in 33.33 m square.
// Scenario "paper": the sensors the paper's controllers use (pose, compass, speeds, sonar,
// regions, landmarks); "table1": all of Table 1 including the 361-beam laser; "physics": no
// sensors (Box2D alone, with robots that, sensing nothing, barely move). The last two columns
// split each tick into its phases (World::step_times).
// With --accuracy it prints what fewer physics substeps cost in accuracy instead.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <iostream>

#include "arena/core/map.h"
#include "arena/core/scenes.h"
#include "arena/core/world.h"
#include "wander.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Speed {
  double ticks_per_s;
  double physics_ms, sensors_ms;  // per tick, from World::step_times
};

Speed Measure(arena::World& world, double min_wall_s, int min_ticks) {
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
  const auto start = Clock::now();
  int ticks = 0;
  double elapsed = 0, physics_s = 0, sensors_s = 0;
  while (ticks < min_ticks || elapsed < min_wall_s) {
    drive();
    ++ticks;
    physics_s += world.step_times().physics_s;
    sensors_s += world.step_times().sensors_s;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  }
  return {ticks / elapsed, 1e3 * physics_s / ticks, 1e3 * sensors_s / ticks};
}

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
  CLI::App app{"Benchmark the Arena core alone."};
  std::string map_path = "maps/easy.png";
  double resolution = 0.1001, min_wall_s = 2.0;
  std::vector<int> robots = {20, 100, 1000, 10000};
  std::vector<std::string> scenarios = {"paper", "table1"};
  int substeps = arena::PhysicsDef{}.substeps;
  bool accuracy = false;
  app.add_option("--map", map_path, "base bitmap (black = occupied)")->check(CLI::ExistingFile);
  app.add_option("--resolution", resolution, "metres per pixel of the base bitmap");
  app.add_option("--robots", robots, "robot counts")->delimiter(',');
  app.add_option("--scenarios", scenarios, "paper and/or table1")->delimiter(',');
  app.add_option("--substeps", substeps, "physics substeps per tick (0: auto)");
  app.add_option("--min-seconds", min_wall_s, "minimum wall time per case");
  app.add_flag("--accuracy", accuracy, "print accuracy versus substeps instead");
  CLI11_PARSE(app, argc, argv);

  if (accuracy) {
    std::cout << "scenario,max_speed_mps,substeps,arc_endpoint_error_m,wall_penetration_max_m,wall_penetration_resting_m,head_on_tunnelled\n";
    for (double speed : {1.6, 4.0})
      for (int s : {1, 2, 4, 10, 50}) Accuracy(s, speed);
    return 0;
  }
  arena::BitmapDef bitmap;
  bitmap.image = map_path;
  bitmap.resolution_m = resolution;
  bitmap.occupied_thresh = bitmap.free_thresh = 0.5;
  const arena::OccupancyGrid base = arena::LoadBitmap(bitmap);
  std::cout << "scenario,robots,substeps,ticks_per_s,real_time_factor,physics_ms_per_tick,sensors_ms_per_tick\n";
  for (const std::string& scenario : scenarios)
    for (int n : robots) {
      arena::WorldDef def = arena::ScaledWorld(base, n, 20, 42);
      def.physics.substeps = substeps;
      def.robots.sensors.laser = scenario == "table1";
      if (scenario == "physics") def.robots.sensors = {false, false, false, false, false, false, false};
      arena::World world(def, 42);
      const Speed speed = Measure(world, min_wall_s, 20);
      std::cout << scenario << "," << n << "," << world.substeps() << "," << speed.ticks_per_s << ","
                << speed.ticks_per_s * def.physics.tick_s << "," << speed.physics_ms << "," << speed.sensors_ms
                << std::endl;
    }
  return 0;
}
