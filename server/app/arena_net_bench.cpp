// arena-net-bench: speed of the whole server with real controller processes, as CSV rows
//   scenario,robots,connections,value,unit
// lockstep: ticks per second with N trivial controller processes (one robot each);
// realtime: tick lateness p50/p99 (ms) with many robots, several per connection.
// The trivial controller is this program started with --client.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "arena/cli.h"
#include "arena/client/client.h"
#include "arena/core/map.h"
#include "arena/core/scenes.h"
#include "child_process.h"

namespace fs = std::filesystem;

namespace {

// answers every sensor message with a constant demand
int RunClient(const std::string& address, int count) {
  const auto a = arena::client::ParseAddress(address);
  arena::client::ConnectOptions options{a.host, a.port, "bench", {}, count};
  options.unix_path = a.unix_path;
  options.shared_memory = a.shared_memory;
  arena::client::Client c(options);
  while (auto s = c.NextSensor(30.0)) c.SendDemand(s->robot, s->tick, 0.3, 0.2);
  return 0;
}

// a world file for n robots: the easy map tiled to keep the density of 20 robots in it
fs::path WriteWorld(const fs::path& dir, const std::string& map, int n) {
  arena::BitmapDef bitmap;
  bitmap.image = map;
  bitmap.resolution_m = 0.1001;
  bitmap.occupied_thresh = bitmap.free_thresh = 0.5;
  const arena::WorldDef def = arena::ScaledWorld(arena::LoadBitmap(bitmap), n, 20, 42);
  const auto& g = def.grid;
  const fs::path pgm = dir / ("world" + std::to_string(n) + ".pgm");
  {
    std::ofstream out(pgm, std::ios::binary);
    out << "P5\n" << g.width << " " << g.height << "\n255\n";
    for (int row = g.height - 1; row >= 0; --row)
      for (int x = 0; x < g.width; ++x) out.put(g.Occupied(x, row) ? char(0) : char(255));
  }
  const fs::path yaml = dir / ("world" + std::to_string(n) + ".yaml");
  std::ofstream out(yaml);
  out << "map: {image: " << pgm.filename().string() << ", resolution_m: " << g.resolution_m << "}\nzones:\n";
  for (const auto& z : def.zones)
    out << "  - {name: " << z.name << ", min_m: [" << z.rect.min_m.x() << ", " << z.rect.min_m.y() << "], max_m: ["
        << z.rect.max_m.x() << ", " << z.rect.max_m.y() << "]}\n";
  out << "robots:\n  poses:\n";
  for (const auto& p : def.robots.poses) out << "    - [" << p.x() << ", " << p.y() << ", " << p.z() << "]\n";
  return yaml;
}

nlohmann::json Run(const fs::path& self, const fs::path& dir, const fs::path& world,
                   const std::vector<std::string>& mode, int robots, int connections, const std::string& log_level,
                   const std::string& transport = "tcp") {
  using arena::launch::ChildProcess;
  const fs::path metrics = dir / "metrics.json";
  std::vector<std::string> args = {(self.parent_path() / "arena-server").string(),
                                   "--world",
                                   world.string(),
                                   "--metrics",
                                   metrics.string(),
                                   "--log-level",
                                   log_level,
                                   "--max-connections",
                                   std::to_string(connections + 8)};
  args.insert(args.end(), mode.begin(), mode.end());
  const std::string socket_path = (dir / "server.sock").string();
  if (transport != "tcp") args.insert(args.end(), {"--listen", "unix:" + socket_path});
  ChildProcess server(args, (dir / "server.log").string(), true);
  std::string line;
  char c;
  while (::read(server.stdout_fd(), &c, 1) == 1 && c != '\n') line += c;
  // the clients read the listening line as they do: its unix=PATH if any, else its tcp=HOST:PORT
  const std::string address = transport == "shm" ? "shm:" + socket_path : line;
  std::vector<std::unique_ptr<ChildProcess>> clients;
  for (int i = 0; i < connections; ++i) {
    const int count = robots / connections + (i < robots % connections);
    clients.push_back(std::make_unique<ChildProcess>(
        std::vector<std::string>{self.string(), "--client", address, "--count", std::to_string(count)},
        (dir / ("client" + std::to_string(i) + ".log")).string()));
  }
  server.Wait(600);
  for (auto& client : clients) client->Wait(10);
  std::ifstream in(metrics);
  return nlohmann::json::parse(in);
}

// the lockstep and realtime cases, one CSV row per figure
void Bench(const std::string& map, double seconds, const std::string& log_level) {
  const fs::path self = fs::canonical("/proc/self/exe");
  const fs::path dir = fs::temp_directory_path() / ("arena-net-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::cout << "scenario,robots,connections,value,unit" << std::endl;
  // lockstep: one process per robot, as the paper runs them, over TCP, over a Unix-domain
  // socket and over shared memory; then 20 robots packed 5 to a process
  const std::vector<std::string> lockstep = {"--mode", "lockstep", "--time-limit", std::to_string(seconds)};
  struct Case {
    const char* name;
    int robots, connections;
    const char* transport;
  };
  for (const Case& c :
       {Case{"lockstep_ticks_per_s", 5, 5, "tcp"}, Case{"lockstep_ticks_per_s", 20, 20, "tcp"},
        Case{"lockstep_unix_ticks_per_s", 20, 20, "unix"}, Case{"lockstep_shm_ticks_per_s", 20, 20, "shm"},
        Case{"lockstep_unix_ticks_per_s", 20, 4, "unix"}, Case{"lockstep_shm_ticks_per_s", 20, 4, "shm"}}) {
    const auto m =
        Run(self, dir, WriteWorld(dir, map, c.robots), lockstep, c.robots, c.connections, log_level, c.transport);
    std::cout << c.name << "," << c.robots << "," << c.connections << ","
              << m["ticks"].get<double>() / m["wall_s"].get<double>() << ",ticks/s" << std::endl;
  }
  // realtime: 10 s of wall time, robots spread over a few connections
  for (auto [n, conns] : {std::pair{100, 4}, std::pair{1000, 10}}) {
    const auto m =
        Run(self, dir, WriteWorld(dir, map, n), {"--mode", "realtime", "--time-limit", "10"}, n, conns, log_level);
    std::cout << "realtime_lateness_p50," << n << "," << conns << "," << m["tick_lateness_ms"]["p50"] << ",ms\n"
              << "realtime_lateness_p99," << n << "," << conns << "," << m["tick_lateness_ms"]["p99"] << ",ms\n"
              << "realtime_tick_work_p50," << n << "," << conns << "," << m["tick_work_ms"]["p50"] << ",ms\n"
              << "realtime_tick_work_p99," << n << "," << conns << "," << m["tick_work_ms"]["p99"] << ",ms\n"
              << "realtime_sensor_dropped," << n << "," << conns << "," << m["sessions"]["sensor_dropped"]
              << ",messages" << std::endl;
  }
  fs::remove_all(dir);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Benchmark arena-server with real controller processes."};
  std::string client_address, map = "maps/easy.png", log_level = "warn";
  int count = 1;
  double seconds = 300.0;  // 3,000 ticks a lockstep case: a moment's scheduling weighs less than in 200
  app.add_option("--client", client_address, "(internal) run as a trivial controller of this server");
  app.add_option("--count", count, "(internal) robots the trivial controller drives");
  app.add_option("--map", map, "base bitmap")->check(CLI::ExistingFile);
  app.add_option("--seconds", seconds, "simulated seconds per lockstep case (10 ticks a second)");
  arena::cli::AddStandardOptions(app, "arena-net-bench", log_level);  // also arena-server's level
  CLI11_PARSE(app, argc, argv);
  arena::cli::StartLogging("arena-net-bench", log_level);
  try {
    if (!client_address.empty()) return RunClient(client_address, count);
    Bench(map, seconds, log_level);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
