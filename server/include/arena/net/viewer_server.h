#pragma once
// The browser viewer's server (docs/viewer.md): the page's files over HTTP and one WebSocket
// per viewer, on the caller's io_context. Each viewer gets the map, then the newest frame:
// a viewer that reads slowly loses frames, never holds a backlog in the server's memory.
// Bad input from a viewer closes that viewer only.
// boost 1.74 asio needs std::exchange declared first
// clang-format off
#include <utility>
#include <boost/asio.hpp>
// clang-format on

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace arena::net {

struct ViewerOptions {
  std::string host = "127.0.0.1";  ///< listen address: loopback unless told otherwise
  uint16_t port = 0;               ///< 0 picks a free one
  std::filesystem::path web_dir;   ///< the page's files (server/web)
  int robots = 0;                  ///< robots a viewer may select: 0 .. robots-1
  size_t max_viewers = 32;         ///< further WebSocket upgrades get HTTP 503
};

/// What each viewer was sent and lost, for the log.
struct ViewerStats {
  int id = 0;
  uint64_t frames_sent = 0;
  uint64_t frames_dropped = 0;  ///< replaced by a newer frame before they could be sent
  size_t queue_peak = 0;        ///< most messages waiting at once (besides the one being written)
};

class ViewerServer {
 public:
  struct Handlers {
    /// The detail message of a robot a viewer selected, built when a frame goes out.
    std::function<std::string(int robot)> detail;
    /// A control command ({"pause": bool}, {"speed": x} or {"seek": tick}); returns an error to send
    /// back to the viewer, or nothing when it was carried out.
    std::function<std::optional<std::string>(const std::string& name, const nlohmann::json& value)> command;
  };

  /// Loads the page's files and listens; throws std::runtime_error on a missing page or a port in use.
  ViewerServer(boost::asio::io_context& io, ViewerOptions options, Handlers handlers);
  ~ViewerServer();

  uint16_t port() const;
  /// "http://HOST:PORT/".
  std::string url() const;
  /// The message every viewer gets first.
  void SetMap(std::string map_message);
  /// Viewers connected now.
  size_t viewer_count() const;
  /// Sends a frame to every viewer, replacing any frame it has not started to send yet; each
  /// viewer that selected a robot also gets that robot's detail.
  void Broadcast(std::string frame);
  /// Sends a message to every viewer that is never dropped (the end of the run).
  void Announce(const std::string& message);
  /// Stops accepting; connected viewers stay until the io_context stops.
  void StopAccepting();
  /// The counters of every viewer, open and closed.
  std::vector<ViewerStats> stats() const;

  class Viewer;
  class HttpSession;

 private:
  friend class Viewer;
  friend class HttpSession;
  void Accept();
  void Closed(Viewer& viewer);

  ViewerOptions opt_;
  Handlers handlers_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer retry_timer_;                             // out of descriptors: accept again a little later
  std::map<std::string, std::pair<std::string, std::string>> files_;  // URL path -> (content type, body)
  std::string map_;
  std::shared_ptr<const std::string> last_frame_;
  std::map<int, std::shared_ptr<Viewer>> viewers_;
  std::vector<ViewerStats> closed_stats_;
  int next_id_ = 1;
};

}  // namespace arena::net
