#include "viewer_hub.h"

#include <spdlog/spdlog.h>

#include "arena/core/canvas.h"
#include "arena/net/viewer_frame.h"

namespace arena::net {

namespace {
// frames at up to 10 Hz of wall time; a little slack so that 10 Hz realtime ticks are all shown
constexpr auto kFramePeriod = std::chrono::milliseconds(90);
}  // namespace

ViewerHub::ViewerHub(boost::asio::io_context& io, const World& world, const ConnectionRegistry& registry,
                     const ServerOptions& opt, Crumbs crumbs, Pace pace)
    : world_(world),
      registry_(registry),
      opt_(opt),
      crumbs_(std::move(crumbs)),
      pace_(std::move(pace)),
      speedup_(opt.speedup) {
  const RecordingInfo info{WorldName(world.def()), opt.run_id, std::string(protocol::ToString(opt.mode)), opt.seed};
  if (!opt.record_path.empty()) recording_ = std::make_unique<RecordingWriter>(opt.record_path, world.def(), info);
  if (opt.viewer_port >= 0) {
    ViewerServer::Handlers handlers{[this](int robot) { return Detail(robot); }, nullptr};
    if (opt.viewer_control)
      handlers.command = [this](const std::string& name, const nlohmann::json& value) { return Command(name, value); };
    viewer_ = std::make_unique<ViewerServer>(
        io, ViewerOptions{opt.viewer_host, uint16_t(opt.viewer_port), opt.viewer_web_dir, world.robot_count()},
        handlers);
    const bool control = opt.viewer_control && opt.mode == protocol::Mode::kRealtime;
    viewer_->SetMap(EncodeViewerMap(world.def(), info, {{"control", control}, {"replay", nullptr}}));
  }
}

void ViewerHub::AfterTick() {
  const auto now = std::chrono::steady_clock::now();
  const bool frame_due = viewer_ && viewer_->viewer_count() > 0 && now - last_frame_at_ >= kFramePeriod;
  if (!recording_ && !frame_due) return;
  Snapshot snapshot = TakeSnapshot(world_, crumbs_());
  if (frame_due) {
    last_frame_at_ = now;
    Stream(snapshot);
  }
  if (recording_) {
    try {
      recording_->Write(std::move(snapshot));
    } catch (const std::exception& e) {
      // the run goes on without its recording
      spdlog::error("recording stopped: {}", e.what());
      recording_.reset();
    }
  }
}

void ViewerHub::End(const std::string& reason) {
  if (viewer_) {
    viewer_->StopAccepting();
    Stream(TakeSnapshot(world_, crumbs_()));
    viewer_->Announce(nlohmann::json{{"type", "end"}, {"reason", reason}, {"tick", world_.tick()}}.dump());
    for (const ViewerStats& s : viewer_->stats())
      spdlog::info("viewer {}: {} frames sent, {} dropped, at most {} waiting", s.id, s.frames_sent, s.frames_dropped,
                   s.queue_peak);
  }
  if (recording_) {
    try {
      recording_->Close(reason);
    } catch (const std::exception& e) {
      spdlog::error("recording: {}", e.what());
    }
  }
}

void ViewerHub::Stream(const Snapshot& snapshot) {
  viewer_->Broadcast(EncodeViewerFrame(snapshot, {{"paused", paused_}, {"speed", speedup_}}));
}

std::string ViewerHub::Detail(int robot) const {
  const RobotRecord& record = registry_.records()[robot];
  return EncodeViewerDetail({robot, world_.tick(), registry_.owner(robot) >= 0 ? record.controller : std::string(),
                             &record.report, &world_.reading(robot),
                             world_.def().robots.sensors.Has(SensorId::kLaser)});
}

std::optional<std::string> ViewerHub::Command(const std::string& name, const nlohmann::json& value) {
  if (opt_.mode != protocol::Mode::kRealtime) return "a lockstep run is paced by its controllers";
  if (name == "seek") return "seek is for replays";
  const bool paused = name == "pause" ? value.get<bool>() : paused_;
  const double speedup = name == "speed" ? value.get<double>() : speedup_;
  if (auto error = pace_(paused, speedup)) return error;
  paused_ = paused;
  speedup_ = speedup;
  Stream(TakeSnapshot(world_, crumbs_()));  // the new pace shows at once, also while paused
  return std::nullopt;
}

}  // namespace arena::net
