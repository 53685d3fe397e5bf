// arena-trial: one trial of the paper's experiments. Starts arena-server and one controller
// process per robot (or per K robots with --robots-per-process K), waits for the end (first goal + window,
// section 5.2.2), and writes DIR/metrics.json and DIR/final.png (crumbs drawn, Figure 3). The world file's robot count,
// start poses and noise hold unless --robots or --noise-variance override them. Exits
// non-zero on failure, and never leaves a child process behind: every child runs in its own
// process group, and a watchdog kills the groups when arena-trial dies, even by SIGKILL.
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>

#include "arena/cli.h"
#include "arena/core/world_def.h"
#include "child_process.h"

namespace fs = std::filesystem;
using arena::launch::ChildProcess;
using arena::launch::GroupGuard;
using nlohmann::json;

namespace {

volatile std::sig_atomic_t g_signal = 0;

// a controller command given as "K:CMD": K processes of CMD
struct Custom {
  int count;
  std::string command;
};

std::string Substitute(std::string text, const std::map<std::string, std::string>& values) {
  for (const auto& [key, value] : values)
    for (size_t at; (at = text.find("{" + key + "}")) != std::string::npos;) text.replace(at, key.size() + 2, value);
  return text;
}

// reads what the child has written to the pipe so far, split into complete lines
struct LineReader {
  int fd;
  std::string partial;
  bool eof = false;
  std::vector<std::string> Read(int timeout_ms) {
    std::vector<std::string> lines;
    pollfd p{fd, POLLIN, 0};
    if (eof || ::poll(&p, 1, timeout_ms) <= 0) return lines;
    char buffer[4096];
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) {
      eof = true;
      return lines;
    }
    partial.append(buffer, size_t(n));
    for (size_t nl; (nl = partial.find('\n')) != std::string::npos; partial.erase(0, nl + 1))
      lines.push_back(partial.substr(0, nl));
    return lines;
  }
};

double Mean(const json& robots, const char* key) {
  double sum = 0;
  int n = 0;
  for (const auto& r : robots)
    if (r.contains("report") && r["report"].contains(key)) {
      sum += r["report"][key].get<double>();
      ++n;
    }
  return n ? sum / n : 0.0;
}

double Sum(const json& robots, const char* key) {
  double sum = 0;
  for (const auto& r : robots)
    if (r.contains("report") && r["report"].contains(key)) sum += r["report"][key].get<double>();
  return sum;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Run one trial: arena-server plus one controller process per robot."};
  std::string world = "maps/easy.yaml", controller = "ant", mode = "lockstep", out_dir = "out/trial",
              log_level = "info";
  std::optional<int> robots_option;
  std::optional<double> noise_option;
  std::optional<int> threads_option;
  int per_process = 1;
  std::string transport = "unix";
  uint64_t seed = 1;
  double window = 120.0, time_limit = 720.0, deadline = 10.0, speedup = 1.0, progress_every = 10.0;
  double start_timeout = 60.0;
  bool quiet = false, video = false, no_record = false, viewer_control = false;
  std::optional<int> viewer_port;
  std::vector<std::string> customs_text, controller_args;
  app.add_option("--world", world, "world file")->check(CLI::ExistingFile)->capture_default_str();
  app.add_option("--controller", controller, "random, directed or ant")
      ->check(CLI::IsMember({"random", "directed", "ant"}))
      ->capture_default_str();
  app.add_option("--robots", robots_option, "number of robots (default: the world file's robots.count and poses)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "seed of the trial (world and controllers)")->capture_default_str();
  app.add_option("--mode", mode, "lockstep or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  app.add_option("--noise-variance", noise_option,
                 "localization noise variance, m^2 (paper 6.1; default: the world file's noise)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads_option,
                 "arena-server's sensing threads (default: the world file's physics.threads)")
      ->check(CLI::Range(0, 256));
  app.add_option("--robots-per-process", per_process,
                 "K: each controller process drives K robots over one connection (and a --custom command with "
                 "{robots} gets K ids); lockstep runs are the same as with one process per robot")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--transport", transport,
                 "how controller processes connect: unix (a Unix-domain socket), shm (that socket, the lines through "
                 "shared memory: PROTOCOL.md) or tcp")
      ->check(CLI::IsMember({"unix", "shm", "tcp"}))
      ->capture_default_str();
  app.add_option("--out", out_dir, "output directory")->capture_default_str();
  app.add_option("--window", window, "simulated seconds after the first goal (paper: 120)")->capture_default_str();
  app.add_option("--time-limit", time_limit,
                 "simulated seconds at most, goal or not (720: a first goal by 600 s completes its 120 s window)")
      ->capture_default_str();
  app.add_option("--deadline", deadline, "lockstep: wall seconds a controller may take per tick")
      ->capture_default_str();
  app.add_option("--speedup", speedup, "realtime: simulated seconds per wall second")->capture_default_str();
  app.add_option("--start-timeout", start_timeout,
                 "wall seconds the server waits for every robot to be claimed; robots unclaimed then are broken")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--custom", customs_text,
                 "\"K:CMD\": K robots run CMD (/bin/sh -c; {server} (TCP HOST:PORT), {address} (what arena-controller "
                 "is given: unix:PATH or HOST:PORT), {seed}, {robot}, {index}, {seed_base} substituted; a CMD with "
                 "{robots} runs once per --robots-per-process robot ids)");
  app.add_option("--controller-arg", controller_args, "extra argument passed to every arena-controller (repeatable)");
  app.add_option("--progress-every", progress_every, "simulated seconds between progress lines")->capture_default_str();
  app.add_flag("--video", video, "also record DIR/run.avi");
  std::map<std::string, std::string> sections;  // world file sections replaced, passed on to arena-server
  for (const char* key : {"failures", "map-events", "radio"})
    app.add_option_function<std::string>(
        std::string("--") + key, [&sections, key](const std::string& yaml) { sections[key] = yaml; },
        std::string("replace the world file's ") + key + " section by this YAML (README)");
  app.add_flag("--no-record", no_record, "do not record the run into DIR/recording.jsonl.gz (docs/recording.md)");
  app.add_option("--viewer", viewer_port, "serve the browser viewer on this port (0 picks a free one)")
      ->check(CLI::Range(0, 65535));
  app.add_flag("--viewer-control", viewer_control, "viewers may pause and set the speed of a realtime run");
  app.add_flag("--quiet", quiet, "no progress output");
  arena::cli::AddStandardOptions(app, "arena-trial", log_level);  // passed on to arena-server
  CLI11_PARSE(app, argc, argv);

  // the world file says how many robots, unless --robots overrides it
  int robots = 0;
  try {
    arena::WorldDef def = arena::LoadWorldFile(world);
    if (robots_option) {
      def.robots.count = *robots_option;
      def.robots.poses.clear();
    }
    for (const auto& [key, yaml] : sections)
      arena::OverrideWorldSection(def, key == "map-events" ? "map_events" : key, yaml);
    robots = def.robots.count;
    // the reference client libraries take a tick's due datagrams once per process, and with the
    // radio model each robot has its own due list (README: radio model)
    if (def.radio.on() && per_process > 1) {
      std::cerr << "arena-trial: the radio model is on: one robot per controller process, not " << per_process << "\n";
      per_process = 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "arena-trial: " << e.what() << "\n";
    return 2;
  }
  std::vector<Custom> customs;
  int custom_robots = 0;
  for (const auto& text : customs_text) {
    static const std::regex kCustom(R"(^(\d+):(.+)$)");
    std::smatch m;
    if (!std::regex_match(text, m, kCustom)) {
      std::cerr << "arena-trial: --custom wants K:CMD, got '" << text << "'\n";
      return 2;
    }
    customs.push_back({std::stoi(m[1]), m[2]});
    custom_robots += customs.back().count;
  }
  if (custom_robots > robots) {
    std::cerr << "arena-trial: --custom asks for " << custom_robots << " robots of " << robots << "\n";
    return 2;
  }

  // children: the server first, then the controllers
  std::signal(SIGINT, [](int s) { g_signal = s; });
  std::signal(SIGTERM, [](int s) { g_signal = s; });
  std::signal(SIGHUP, [](int s) { g_signal = s; });
  const auto wall_start = std::chrono::steady_clock::now();
  const fs::path out(out_dir), logs = out / "logs";
  fs::create_directories(logs);
  fs::remove(out / "metrics.json");
  const fs::path bin = fs::canonical("/proc/self/exe").parent_path();
  std::vector<std::string> server_args = {(bin / "arena-server").string(),
                                          "--world",
                                          world,
                                          "--seed",
                                          std::to_string(seed),
                                          "--mode",
                                          mode,
                                          "--goal-window",
                                          std::to_string(window),
                                          "--time-limit",
                                          std::to_string(time_limit),
                                          "--deadline",
                                          std::to_string(deadline),
                                          "--speedup",
                                          std::to_string(speedup),
                                          "--metrics",
                                          (out / "server_metrics.json").string(),
                                          "--screenshot",
                                          (out / "final.png").string(),
                                          "--crumbs",
                                          (out / "crumbs.json").string(),
                                          "--progress-every",
                                          std::to_string(progress_every),
                                          "--start-timeout",
                                          std::to_string(start_timeout),
                                          "--log-level",
                                          log_level};
  if (robots_option) server_args.insert(server_args.end(), {"--robots", std::to_string(*robots_option)});
  if (noise_option) server_args.insert(server_args.end(), {"--noise-variance", json(*noise_option).dump()});
  // a short path: sun_path holds 107 bytes, an output directory may be longer
  const fs::path unix_socket = fs::temp_directory_path() / ("arena-trial-" + std::to_string(::getpid()) + ".sock");
  if (transport != "tcp") server_args.insert(server_args.end(), {"--listen", "unix:" + unix_socket.string()});
  if (threads_option) server_args.insert(server_args.end(), {"--threads", std::to_string(*threads_option)});
  if (video) server_args.insert(server_args.end(), {"--video", (out / "run.avi").string()});
  for (const auto& [key, yaml] : sections) server_args.insert(server_args.end(), {"--" + key, yaml});
  if (!no_record) server_args.insert(server_args.end(), {"--record", (out / "recording.jsonl.gz").string()});
  if (viewer_port) server_args.insert(server_args.end(), {"--viewer", std::to_string(*viewer_port)});
  if (viewer_control) server_args.push_back("--viewer-control");
  // the pictures draw the crumbs the controllers hold: the server counts their lifetime as they do
  for (size_t i = 0; i < controller_args.size(); ++i) {
    const std::string& arg = controller_args[i];
    const auto value = [&](const std::string& flag) -> std::optional<std::string> {
      if (arg.rfind(flag + "=", 0) == 0) return arg.substr(flag.size() + 1);
      if (arg == flag && i + 1 < controller_args.size()) return controller_args[i + 1];
      return std::nullopt;
    };
    if (auto v = value("--crumb-lifetime")) server_args.insert(server_args.end(), {"--crumb-lifetime", *v});
    if (auto v = value("--crumb-lifetime-from"); v && *v == "drop") server_args.push_back("--crumb-lifetime-from-drop");
  }
  int failures = 0;
  std::vector<std::string> problems;
  json commands = json::array();
  // what ran, for progress lines, the summary and the metrics: "ant x8 + custom x2"
  std::string team;
  for (const auto& custom : customs) team += (team.empty() ? "" : " + ") + ("custom x" + std::to_string(custom.count));
  if (robots > custom_robots)
    team = controller + " x" + std::to_string(robots - custom_robots) + (team.empty() ? "" : " + " + team);
  try {
    GroupGuard guard;
    ChildProcess server(server_args, (logs / "server.log").string(), true);
    guard.Add(server.pid());
    LineReader reader{server.stdout_fd(), {}};
    std::string address;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    // also when interrupted: a server stopped before it handles signals would write no metrics
    while (address.empty()) {
      for (const auto& line : reader.Read(100))
        if (line.rfind("arena-server listening", 0) == 0) address = line;
      if (server.Poll() || reader.eof || std::chrono::steady_clock::now() > give_up) {
        std::cerr << "arena-trial: arena-server did not start (see " << (logs / "server.log").string() << ")\n";
        return 1;
      }
    }
    const std::string host_port = std::regex_replace(address, std::regex(R"(.*tcp=(\S+).*)"), "$1");
    const std::string controller_address = transport == "tcp" ? host_port : transport + ":" + unix_socket.string();
    if (std::smatch url; std::regex_search(address, url, std::regex(R"(viewer=(\S+))")))
      std::cerr << "arena-trial: viewer " << url[1] << "\n";

    std::vector<std::unique_ptr<ChildProcess>> controllers;
    int index = 0;
    // a process for robots index .. index + n - 1, logging to controller-INDEX.log
    std::vector<std::string> log_paths;
    auto launch = [&](std::vector<std::string> args, int n) {
      commands.push_back(args);
      log_paths.push_back((logs / ("controller-" + std::to_string(index) + ".log")).string());
      controllers.push_back(std::make_unique<ChildProcess>(args, log_paths.back()));
      guard.Add(controllers.back()->pid());
      index += n;
    };
    // no controllers for a trial interrupted before the server listened: it only writes the metrics
    // robots index .. index + n - 1 as "{robots}" and "--robot" lists
    auto ids = [](int first, int n, const char* sep) {
      std::string text;
      for (int r = first; r < first + n; ++r) text += (r > first ? sep : "") + std::to_string(r);
      return text;
    };
    for (const auto& custom : customs) {
      const bool packed = custom.command.find("{robots}") != std::string::npos;
      for (int k = 0; k < custom.count && !g_signal;) {
        const int n = packed ? std::min(per_process, custom.count - k) : 1;
        const std::string cmd = Substitute(custom.command, {{"server", host_port},
                                                            {"address", controller_address},
                                                            {"seed", std::to_string(seed * 1000 + index)},
                                                            {"seed_base", std::to_string(seed * 1000)},
                                                            {"index", std::to_string(index)},
                                                            {"robot", std::to_string(index)},
                                                            {"robots", ids(index, n, " ")}});
        launch({"/bin/sh", "-c", "exec " + cmd}, n);
        k += n;
      }
    }
    while (index < robots && !g_signal) {
      // a packed process seeds each robot as the robot's own process would (--seed-per-robot)
      const int n = std::min(per_process, robots - index);
      std::vector<std::string> args = {(bin / "arena-controller").string(), "--type", controller, "--server",
                                       controller_address};
      for (int r = index; r < index + n; ++r) args.insert(args.end(), {"--robot", std::to_string(r)});
      if (n == 1)
        args.insert(args.end(), {"--seed", std::to_string(seed * 1000 + index)});
      else
        args.insert(args.end(), {"--seed", std::to_string(seed * 1000), "--seed-per-robot"});
      args.insert(args.end(), {"--name", controller});
      args.insert(args.end(), controller_args.begin(), controller_args.end());
      launch(args, n);
    }

    // wait for the server to end the run, showing progress
    const bool tty = ::isatty(STDERR_FILENO);
    std::vector<bool> reported(controllers.size(), false);
    while (!server.Poll()) {
      if (g_signal) {
        std::cerr << "\narena-trial: interrupted; stopping the server\n";
        server.Signal(SIGTERM);
        server.Wait(10.0);
        break;
      }
      for (const auto& line : reader.Read(200))
        if (!quiet && line.rfind("progress ", 0) == 0) {
          std::cerr << (tty ? "\r" : "") << "[" << team << " seed " << seed << "] " << line.substr(9)
                    << (tty ? "   " : "\n") << std::flush;
        }
      for (size_t i = 0; i < controllers.size(); ++i)
        if (auto st = controllers[i]->Poll(); st && *st != 0 && !reported[i]) {
          reported[i] = true;
          ++failures;
          problems.push_back("controller " + std::to_string(i) + " exited with status " + std::to_string(*st) +
                             " (see " + log_paths[i] + ")");
          std::cerr << "\narena-trial: " << problems.back() << "; stopping the trial\n";
          server.Signal(SIGTERM);  // a failed controller makes the trial invalid: end it now
        }
    }
    if (!quiet && tty) std::cerr << "\n";
    const int server_status = server.Wait(30.0).value_or(-1);
    std::error_code ignored;
    fs::remove(unix_socket, ignored);  // the server removes it, unless it died
    if (server_status != 0) problems.push_back("arena-server exited with status " + std::to_string(server_status));
    // the controllers got "end": give them a moment, then make sure
    for (size_t i = 0; i < controllers.size(); ++i) {
      const int st = controllers[i]->Wait(2.0) ? *controllers[i]->Poll() : controllers[i]->Terminate(1.0);
      if (st != 0 && !reported[i] && !g_signal && server_status == 0) {
        ++failures;
        problems.push_back("controller " + std::to_string(i) + " exited with status " + std::to_string(st));
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "arena-trial: " << e.what() << "\n";
    return 1;
  }

  // the trial's metrics: the server's, plus what the trial knows and the controllers reported
  json m;
  try {
    std::ifstream in(out / "server_metrics.json");
    m = json::parse(in);
  } catch (const std::exception& e) {
    std::cerr << "arena-trial: no metrics from the server (" << e.what() << "); see " << (logs / "server.log").string()
              << "\n";
    return 1;
  }
  // lockstep: a robot nobody claimed by the start never moves; it counts as broken from tick 0
  json unclaimed = json::array();
  if (m["mode"] == "lockstep" && m.value("ticks", 0) > 0)
    for (auto& r : m["per_robot"])
      if (!r.value("claimed", true) && !r.value("broken", false)) {
        r["broken"] = true;
        r["broken_tick"] = 0;
        r["broken_time_s"] = 0.0;
        r["broken_reason"] = "unclaimed";
        unclaimed.push_back(r["id"]);
      }
  if (!unclaimed.empty()) {
    m["broken_robots"] = m["broken_robots"].get<int>() + int(unclaimed.size());
    std::cerr << "arena-trial: " << unclaimed.size() << " robot(s) never claimed (" << unclaimed.dump()
              << "): a controller never joined; counted as broken\n";
  }
  m["unclaimed_robots"] = unclaimed;
  const json& per_robot = m["per_robot"];
  // labels say what ran: the built-in controller only if some robots ran it
  m["controller"] = robots > custom_robots ? controller : std::string("custom");
  m["team"] = team;
  m["noise_variance"] = m["noise"]["position_variance_m2"];
  m["window_s"] = window;
  m["random_walk_fraction"] = Mean(per_robot, "random_walk_fraction");
  m["random_walk_frustration_fraction"] = Mean(per_robot, "random_walk_frustration_fraction");
  m["random_walk_no_crumbs_fraction"] = Mean(per_robot, "random_walk_no_crumbs_fraction");
  m["crumbs_sent"] = Sum(per_robot, "crumbs_announced");
  m["crumbs_received"] = Sum(per_robot, "crumbs_received");
  m["trial_wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  m["controller_failures"] = failures;
  m["problems"] = problems;
  m["commands"] = commands;
  m["customs"] = customs_text;
  {
    std::ofstream o(out / "metrics.json.tmp");
    o << m.dump(2) << "\n";
  }
  fs::rename(out / "metrics.json.tmp", out / "metrics.json");
  if (!quiet)
    std::cerr << "arena-trial: " << team << " on " << world << " seed " << seed << ": first goal "
              << (m["time_to_first_goal_s"].is_null() ? std::string("never") : m["time_to_first_goal_s"].dump())
              << " s, deliveries " << m["deliveries"] << " in the window, " << m["broken_robots"] << " broken, "
              << m["trial_wall_s"].get<double>() << " s wall -> " << (out / "metrics.json").string() << "\n";
  if (g_signal) return 128 + g_signal;
  if (!problems.empty()) {
    for (const auto& p : problems) std::cerr << "arena-trial: " << p << "\n";
    return 1;
  }
  return 0;
}
