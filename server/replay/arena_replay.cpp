// arena-replay: opens a recording (docs/recording.md) and serves it to the browser viewer with a
// time slider, or renders it: --screenshot T OUT draws the tick at T simulated seconds, --video
// OUT one frame per tick. The first stdout line of a served replay says where:
//   arena-replay serving http://HOST:PORT/ ticks=N
// boost 1.74 asio needs std::exchange declared first
// clang-format off
#include <utility>
#include <boost/asio.hpp>
// clang-format on

#include <spdlog/spdlog.h>

#include <cmath>
#include <iostream>

#include "arena/cli.h"
#include "arena/net/viewer_frame.h"
#include "arena/net/viewer_server.h"
#include "arena/record/recording.h"
#ifdef ARENA_HAVE_RENDER
#include "arena/render/png_canvas.h"
#endif

namespace {

namespace asio = boost::asio;
using arena::Recording;

constexpr auto kFramePeriod = std::chrono::milliseconds(100);  // the viewer's 10 Hz

// plays a recording to the viewers: one frame every 100 ms of wall time, `speed` simulated
// seconds per wall second, paused at the last tick
class Player {
 public:
  Player(asio::io_context& io, const Recording& rec, arena::net::ViewerOptions options, double speed)
      : rec_(rec), timer_(io), speed_(speed) {
    options.robots = rec.def.robots.count;
    arena::net::ViewerServer::Handlers handlers{
        [this](int robot) {
          return arena::net::EncodeViewerDetail({robot, rec_.ticks[index_].tick, "", nullptr, nullptr, false});
        },
        [this](const std::string& name, const nlohmann::json& value) { return Command(name, value); }};
    viewer_ = std::make_unique<arena::net::ViewerServer>(io, std::move(options), handlers);
    viewer_->SetMap(arena::net::EncodeViewerMap(
        rec.def, rec.info,
        {{"control", true},
         {"replay",
          {{"first_tick", rec.ticks.front().tick},
           {"last_tick", rec.ticks.back().tick},
           {"end_reason", rec.end_reason ? nlohmann::json(*rec.end_reason) : nlohmann::json()},
           {"truncated", rec.truncated}}}}));
    Show();
    Schedule();
  }

  std::string url() const { return viewer_->url(); }

 private:
  void Schedule() {
    timer_.expires_after(kFramePeriod);
    timer_.async_wait([this](boost::system::error_code ec) {
      if (ec) return;
      if (!paused_) {
        const double step_s = speed_ * std::chrono::duration<double>(kFramePeriod).count();
        const auto ticks = std::max<int64_t>(1, std::llround(step_s / rec_.def.physics.tick_s));
        index_ = arena::TickIndex(rec_, rec_.ticks[index_].tick + ticks);
        if (index_ + 1 == rec_.ticks.size()) paused_ = true;
        Show();
      }
      Schedule();
    });
  }

  std::optional<std::string> Command(const std::string& name, const nlohmann::json& value) {
    if (name == "pause") paused_ = value.get<bool>();
    if (name == "speed") speed_ = value.get<double>();
    if (name == "seek") index_ = arena::TickIndex(rec_, value.get<int64_t>());
    if (name == "pause" && !paused_ && index_ + 1 == rec_.ticks.size()) index_ = 0;  // play again from the start
    Show();
    return std::nullopt;
  }

  void Show() {
    viewer_->Broadcast(arena::net::EncodeViewerFrame(rec_.ticks[index_], {{"paused", paused_}, {"speed", speed_}}));
  }

  const Recording& rec_;
  asio::steady_timer timer_;
  std::unique_ptr<arena::net::ViewerServer> viewer_;
  size_t index_ = 0;
  bool paused_ = false;
  double speed_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Replay a recorded Arena run in the browser viewer, or render it."};
  std::string file, log_level = "info", video;
  std::optional<std::pair<double, std::string>> screenshot;
  arena::net::ViewerOptions options;
  options.web_dir = ARENA_WEB_DIR;
  double speed = 1.0;
  app.add_option("file", file, "recording (.jsonl.gz)")->required()->check(CLI::ExistingFile);
  app.add_option("--host", options.host, "listen address (loopback by default)");
  app.add_option("--port", options.port, "HTTP/WebSocket port; 0 picks a free one");
  app.add_option("--web", options.web_dir, "folder of the viewer's page files")->check(CLI::ExistingDirectory);
  app.add_option("--speed", speed, "simulated seconds per wall second")->check(CLI::Range(0.001, 1000.0));
  app.add_option("--screenshot", screenshot, "T OUT: draw the tick at T simulated seconds into the PNG OUT");
  app.add_option("--video", video, "draw every tick into the MJPG video (AVI) OUT");
  arena::cli::AddStandardOptions(app, "arena-replay", log_level);
  CLI11_PARSE(app, argc, argv);
  arena::cli::StartLogging("arena-replay", log_level);
  try {
    const Recording rec = arena::ReadRecording(file);
    if (rec.ticks.empty()) throw std::runtime_error(file + ": no ticks recorded");
    if (rec.truncated) spdlog::warn("{}: the run did not end (killed?): {} ticks recorded", file, rec.ticks.size());
    if (screenshot || !video.empty()) {
#ifdef ARENA_HAVE_RENDER
      if (screenshot) {
        const auto& [t, out] = *screenshot;
        const arena::Snapshot& s = rec.ticks[arena::TickIndex(rec, std::llround(t / rec.def.physics.tick_s))];
        arena::DrawOptions draw;
        draw.caption = arena::FinalCaption(rec.def, s);
        arena::SaveScreenshot(rec.def, s, draw, out);
        spdlog::info("tick {} ({} s) -> {}", s.tick, s.time_s, out);
      }
      if (!video.empty()) {
        arena::VideoRecorder recorder(video, rec.def.grid.Bounds(), 1.0 / rec.def.physics.tick_s);
        arena::DrawOptions draw;
        for (const arena::Snapshot& s : rec.ticks) {
          draw.caption = "t=" + std::to_string(int(s.time_s)) + " s";
          recorder.AddFrame(rec.def, s, draw);
        }
        spdlog::info("{} frames -> {}", recorder.frames(), video);
      }
      return 0;
#else
      spdlog::error("this build has no renderer (built without OpenCV): --screenshot and --video need it");
      return 1;
#endif
    }
    asio::io_context io;
    Player player(io, rec, options, speed);
    asio::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&](boost::system::error_code, int) { io.stop(); });
    std::cout << "arena-replay serving " << player.url() << " ticks=" << rec.ticks.size() << std::endl;
    io.run();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
