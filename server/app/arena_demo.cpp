// arena-demo: the core alone, headless: a world, in-process sonar wanderers, a picture and
// metrics. (The full demo trial with controller processes is arena-trial.)
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "arena/cli.h"
#include "arena/core/error.h"
#include "arena/core/world.h"
#include "arena/render/png_canvas.h"
#include "wander.h"

int main(int argc, char** argv) {
  CLI::App app{"Run the Arena core headless with in-process wanderers; write a picture and metrics."};
  std::string world_path = "maps/easy.yaml", out_dir = "out/demo", log_level = "info";
  uint64_t seed = 1;
  int robots = 0;
  double seconds = 60.0;
  app.add_option("--world", world_path, "world file (YAML)")->check(CLI::ExistingFile);
  app.add_option("--out", out_dir, "output directory");
  app.add_option("--seed", seed, "random seed");
  app.add_option("--robots", robots, "number of robots (0: the world file's count)");
  app.add_option("--seconds", seconds, "simulated seconds");
  arena::cli::AddStandardOptions(app, "arena-demo", log_level);
  CLI11_PARSE(app, argc, argv);
  arena::cli::StartLogging("arena-demo", log_level);
  try {
    arena::WorldDef def = arena::LoadWorldFile(world_path);
    if (robots > 0) def.robots.count = robots;
    arena::World world(def, seed);
    std::filesystem::create_directories(out_dir);
    arena::Rng rng(seed, 999);
    const auto start = std::chrono::steady_clock::now();
    const int64_t ticks = int64_t(seconds / def.physics.tick_s);
    for (int64_t t = 0; t < ticks; ++t) {
      for (int i = 0; i < world.robot_count(); ++i) {
        double v, w;
        arena::Wander(world.reading(i), rng, def.robots.max_speed_mps, v, w);
        world.SetDemand(i, v, w);
      }
      world.Step();
      if (t % 100 == 0) std::cerr << "\rsimulated " << world.time_s() << " / " << seconds << " s" << std::flush;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cerr << "\n";
    arena::DrawOptions options;
    options.sonar = true;
    options.caption = "arena-demo t=" + std::to_string(int(world.time_s())) + " s";
    arena::SaveScreenshot(world, options, std::filesystem::path(out_dir) / "final.png");
    nlohmann::json m = {{"world", world_path},
                        {"seed", seed},
                        {"robots", world.robot_count()},
                        {"simulated_s", world.time_s()},
                        {"wall_s", wall},
                        {"real_time_factor", world.time_s() / wall},
                        {"deliveries", world.task().deliveries},
                        {"stalled_robot_ticks", world.task().stalled_robot_ticks},
                        {"state_hash", world.StateHash()}};
    if (world.task().first_goal_s) m["time_to_first_goal_s"] = *world.task().first_goal_s;
    std::ofstream(std::filesystem::path(out_dir) / "metrics.json") << m.dump(2) << "\n";
    std::cout << m.dump(2) << "\nwrote " << out_dir << "/final.png and metrics.json\n";
  } catch (const arena::LoadError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
