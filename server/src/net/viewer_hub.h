#pragma once
// What the server shows of its run outside the controllers: the browser viewer (frames at up to
// 10 Hz of wall time) and the recording (every tick). Both only read the world, so a run goes the
// same with and without them.
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "arena/core/world.h"
#include "arena/net/server.h"
#include "arena/net/viewer_server.h"
#include "arena/record/recording.h"
#include "connection_registry.h"

namespace arena::net {

class ViewerHub {
 public:
  /// Sets the realtime pace (paused or not, simulated seconds per wall second); returns an error
  /// when the run cannot be paced now.
  using Pace = std::function<std::optional<std::string>(bool paused, double speedup)>;

  /// Whether the options ask for a viewer or a recording.
  static bool Wanted(const ServerOptions& opt) { return opt.viewer_port >= 0 || !opt.record_path.empty(); }

  /// The crumbs alive now.
  using Crumbs = std::function<std::span<const CrumbMark>()>;

  /// Opens the viewer's port and the recording as the options say; throws on a port in use or an
  /// unwritable file.
  ViewerHub(boost::asio::io_context& io, const World& world, const ConnectionRegistry& registry,
            const ServerOptions& opt, Crumbs crumbs, Pace pace);

  /// After every tick (and once before the first): records it, and streams it when a frame is due.
  void AfterTick();
  /// At the end: the last frame, the end message to the viewers, the recording's end line.
  void End(const std::string& reason);

  /// The viewer's address, empty without one.
  std::string url() const { return viewer_ ? viewer_->url() : std::string(); }

 private:
  void Stream(const Snapshot& snapshot);
  std::string Detail(int robot) const;
  std::optional<std::string> Command(const std::string& name, const nlohmann::json& value);

  const World& world_;
  const ConnectionRegistry& registry_;
  const ServerOptions& opt_;
  Crumbs crumbs_;
  Pace pace_;
  bool paused_ = false;
  double speedup_;
  std::unique_ptr<ViewerServer> viewer_;
  std::unique_ptr<RecordingWriter> recording_;
  std::chrono::steady_clock::time_point last_frame_at_{};
};

}  // namespace arena::net
