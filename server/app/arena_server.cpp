// arena-server: loads a world and serves robot controllers over TCP (protocol/PROTOCOL.md).
// The first stdout line says where it listens:
//   arena-server listening tcp=HOST:PORT udp=PORT run=RUNID [unix=PATH] [viewer=http://HOST:PORT/]
#include <spdlog/spdlog.h>

#include <iostream>
#include <map>

#include "arena/cli.h"
#include "arena/core/error.h"
#include "arena/core/world.h"
#include "arena/net/server.h"
#ifdef ARENA_HAVE_RENDER
#include "arena/render/png_canvas.h"
#endif

int main(int argc, char** argv) {
  CLI::App app{"Arena simulation server: robots in a bitmap world, controllers over TCP."};
  std::string world_path, mode = "lockstep", log_level = "info", screenshot, video;
  arena::net::ServerOptions opt;
  int robots = 0, threads = -1;
  double noise_variance = -1;
  app.add_option("--world", world_path, "world file (YAML)")->required()->check(CLI::ExistingFile);
  app.add_option("--host", opt.host, "listen address (loopback by default)");
  app.add_option("--port", opt.port, "TCP port; 0 picks a free one");
  std::string listen;
  app.add_option("--listen", listen, "unix:PATH: also listen on this Unix-domain socket (PROTOCOL.md, transports)")
      ->check([](const std::string& v) {
        return v.rfind("unix:", 0) == 0 && v.size() > 5 ? std::string() : "want unix:PATH, got '" + v + "'";
      });
  app.add_option("--crumb-port", opt.crumb_port, "UDP crumb channel port; 0 picks a free one");
  app.add_option("--crumb-address", opt.crumb_address, "broadcast address controllers send crumbs to");
  app.add_option("--mode", mode, "realtime or lockstep")->check(CLI::IsMember({"realtime", "lockstep"}));
  app.add_option("--seed", opt.seed, "random seed of the run (start poses, noise)");
  app.add_option("--speedup", opt.speedup, "realtime: simulated seconds per wall second")->check(CLI::PositiveNumber);
  app.add_option("--robots", robots, "override the world file's robot count");
  app.add_option("--noise-variance", noise_variance, "override noise.position_variance_m2 (m^2)");
  std::map<std::string, std::string> sections;  // world file sections replaced by the command line
  for (const char* key : {"failures", "map_events", "radio"})
    app.add_option_function<std::string>(
        std::string("--") + (std::string(key) == "map_events" ? "map-events" : key),
        [&sections, key](const std::string& yaml) { sections[key] = yaml; },
        std::string("replace the world file's '") + key + "' section by this YAML (README)");
  app.add_option("--time-limit", opt.time_limit_s, "end after this many simulated seconds (0: none)");
  app.add_option("--goal-window", opt.goal_window_s, "end this many seconds after the first goal (<0: never)");
  app.add_option("--deadline", opt.deadline_s, "lockstep: wall seconds a controller may take per tick");
  app.add_option("--wait-for", opt.wait_for, "start once this many robots are claimed (-1: all)");
  app.add_option("--start-timeout", opt.start_timeout_s, "start anyway after this many seconds");
  app.add_option("--max-connections", opt.max_connections, "cap on simultaneous connections");
  app.add_option("--crumb-lifetime", opt.crumb_lifetime_s,
                 "seconds a crumb is drawn after it reached the controllers (as their --crumb-lifetime)");
  app.add_flag("--crumb-lifetime-from-drop", opt.crumb_lifetime_from_drop,
               "draw a crumb for its lifetime after it was dropped (as --crumb-lifetime-from drop)");
  app.add_option("--run-id", opt.run_id, "run id carried by crumb datagrams (default: random)");
  app.add_option("--screenshot", screenshot, "write a PNG of the final state");
  app.add_option("--video", video, "write an MJPG video (AVI), one frame per tick");
  app.add_option("--metrics", opt.metrics_path, "write metrics (JSON) at the end");
  app.add_option("--crumbs", opt.crumbs_path, "write the crumbs alive at the end (JSON [[x, y, heading], ...])");
  app.add_option("--threads", threads, "override physics.threads: sensing threads (0: one per core)")
      ->check(CLI::Range(0, 256));
  app.add_option("--progress-every", opt.progress_every_s,
                 "print a progress line on stdout every this many simulated s");
  opt.viewer_web_dir = ARENA_WEB_DIR;
  app.add_option("--viewer", opt.viewer_port, "serve the browser viewer on this port (0 picks a free one)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--viewer-host", opt.viewer_host, "the viewer's listen address (loopback by default)");
  app.add_flag("--viewer-control", opt.viewer_control, "viewers may pause and set the speed of a realtime run");
  app.add_option("--viewer-web", opt.viewer_web_dir, "folder of the viewer's page files")
      ->check(CLI::ExistingDirectory);
  app.add_option("--record", opt.record_path, "record every tick to this file (gzip JSON Lines, docs/recording.md)");
  arena::cli::AddStandardOptions(app, "arena-server", log_level);
  CLI11_PARSE(app, argc, argv);
  arena::cli::StartLogging("arena-server", log_level);
  opt.mode = mode == "realtime" ? arena::protocol::Mode::kRealtime : arena::protocol::Mode::kLockstep;
  opt.world_name = world_path;
  if (!listen.empty()) opt.unix_path = listen.substr(5);
  try {
    arena::WorldDef def = arena::LoadWorldFile(world_path);
    if (robots > 0) {
      def.robots.count = robots;
      def.robots.poses.clear();
    }
    if (noise_variance >= 0) def.noise.position_variance_m2 = noise_variance;
    for (const auto& [key, yaml] : sections) arena::OverrideWorldSection(def, key, yaml);
    if (threads >= 0) def.physics.threads = threads;
    if (def.robots.count == 0) throw arena::LoadError(world_path, "key 'robots.count': 0 robots, nothing to serve");
    arena::net::ServerHooks hooks;
#ifdef ARENA_HAVE_RENDER
    std::unique_ptr<arena::VideoRecorder> recorder;
    if (!video.empty()) {
      recorder = std::make_unique<arena::VideoRecorder>(video, def.grid.Bounds(), 1.0 / def.physics.tick_s);
      hooks.on_tick = [&](const arena::World& w, std::span<const arena::CrumbMark> crumbs) {
        recorder->AddFrame(w, {.crumbs = crumbs, .caption = "t=" + std::to_string(int(w.time_s())) + " s"});
      };
    }
    if (!screenshot.empty())
      hooks.on_end = [&](const arena::World& w, std::span<const arena::CrumbMark> crumbs) {
        arena::SaveScreenshot(w, {.crumbs = crumbs, .caption = arena::FinalCaption(w)}, screenshot);
      };
#else
    if (!video.empty() || !screenshot.empty())
      spdlog::warn("this build has no renderer (built without OpenCV): --screenshot and --video are ignored");
#endif
    arena::net::Server server(std::move(def), opt, hooks);
    std::cout << "arena-server listening tcp=" << opt.host << ":" << server.tcp_port() << " udp=" << server.udp_port()
              << " run=" << server.run_id() << (opt.unix_path.empty() ? "" : " unix=" + opt.unix_path)
              << (server.viewer_url().empty() ? "" : " viewer=" + server.viewer_url()) << std::endl;
    const std::string reason = server.Run();
    spdlog::info("done: {}", reason);
  } catch (const arena::LoadError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
