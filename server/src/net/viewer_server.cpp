#include "arena/net/viewer_server.h"

#include <spdlog/spdlog.h>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cmath>
#include <deque>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace arena::net {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using asio::ip::tcp;
using nlohmann::json;

namespace {

constexpr size_t kMaxCommandBytes = 4096;  // the page's commands are a few dozen bytes
constexpr size_t kMaxRequestBytes = 8192;
constexpr size_t kMaxWaiting = 16;  // undroppable messages (errors, the end) waiting for one viewer
constexpr double kMaxSpeed = 1000.0;
constexpr auto kHttpTimeout = std::chrono::seconds(30);
constexpr auto kViewerIdleTimeout = std::chrono::seconds(60);  // a viewer that answers no ping is closed

std::string ContentType(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  return "application/octet-stream";
}

}  // namespace

class ViewerServer::Viewer : public std::enable_shared_from_this<Viewer> {
 public:
  Viewer(tcp::socket socket, ViewerServer& owner, int id) : ws_(std::move(socket)), owner_(owner) { stats_.id = id; }

  void Start(http::request<http::string_body> request) {
    beast::get_lowest_layer(ws_).expires_never();  // the WebSocket keeps its own timeouts
    auto timeouts = websocket::stream_base::timeout::suggested(beast::role_type::server);
    timeouts.idle_timeout = kViewerIdleTimeout;
    ws_.set_option(timeouts);
    ws_.read_message_max(kMaxCommandBytes);
    ws_.auto_fragment(false);  // a frame goes out as one message, not in 4 kB pieces
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return self->Gone(ec.message());
      self->owner_.viewers_[self->stats_.id] = self;
      spdlog::info("viewer {} connected", self->stats_.id);
      self->Push(std::make_shared<const std::string>(self->owner_.map_), Kind::kOther);
      if (self->owner_.last_frame_) self->PushFrame(self->owner_.last_frame_, nullptr);
      self->Read();
    });
  }

  /// A frame and the selected robot's detail, replacing the frame and detail still waiting.
  void PushFrame(std::shared_ptr<const std::string> frame, std::shared_ptr<const std::string> detail) {
    if (closing_) return;
    for (auto it = waiting_.begin(); it != waiting_.end();) {
      if (it->kind == Kind::kOther) {
        ++it;
        continue;
      }
      if (it->kind == Kind::kFrame) ++stats_.frames_dropped;
      it = waiting_.erase(it);
    }
    Push(std::move(frame), Kind::kFrame);
    if (detail) Push(std::move(detail), Kind::kDetail);
  }

  void Push(std::shared_ptr<const std::string> message, int kind) {
    if (closing_) return;
    waiting_.push_back({std::move(message), kind});
    stats_.queue_peak = std::max(stats_.queue_peak, waiting_.size());
    if (waiting_.size() > kMaxWaiting) return Fail("does not read what it is sent");
    if (!writing_) WriteNext();
  }

  int selected() const { return selected_; }
  const ViewerStats& stats() const { return stats_; }

  // what a waiting message is: frames and details may be dropped for newer ones
  struct Kind {
    static constexpr int kOther = 0, kFrame = 1, kDetail = 2;
  };

 private:
  struct Out {
    std::shared_ptr<const std::string> text;
    int kind;
  };

  void WriteNext() {
    if (closing_ || waiting_.empty()) {
      writing_ = false;
      return;
    }
    writing_ = true;
    in_flight_ = std::move(waiting_.front());
    waiting_.pop_front();
    ws_.text(true);
    ws_.async_write(asio::buffer(*in_flight_.text), [self = shared_from_this()](beast::error_code ec, size_t) {
      if (ec) return self->Gone(ec.message());
      if (self->in_flight_.kind == Kind::kFrame) ++self->stats_.frames_sent;
      self->in_flight_ = {};
      self->WriteNext();
    });
  }

  void Read() {
    ws_.async_read(input_, [self = shared_from_this()](beast::error_code ec, size_t) {
      if (ec == websocket::error::message_too_big) return self->Fail("sent a message over the size limit");
      if (ec) return self->Gone(ec.message());
      if (!self->ws_.got_text()) return self->Fail("sent a binary message");
      const std::string text = beast::buffers_to_string(self->input_.data());
      self->input_.consume(self->input_.size());
      self->Handle(text);
      if (!self->closing_) self->Read();
    });
  }

  // a command is a JSON object with one key (docs/viewer.md); anything else closes this viewer
  void Handle(const std::string& text) {
    const json j = json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || j.size() != 1) return Fail("sent something that is not a command");
    const std::string name = j.begin().key();
    const json& value = j.begin().value();
    if (name == "select") {
      if (!value.is_number_integer() || value.get<int64_t>() < -1 || value.get<int64_t>() >= owner_.opt_.robots)
        return Fail("selected no such robot");
      selected_ = value.get<int>();
      if (selected_ >= 0 && owner_.last_frame_ && owner_.handlers_.detail)
        Push(std::make_shared<const std::string>(owner_.handlers_.detail(selected_)), Kind::kDetail);
      return;
    }
    const bool valid = (name == "pause" && value.is_boolean()) ||
                       (name == "speed" && value.is_number() && std::isfinite(value.get<double>()) &&
                        value.get<double>() > 0 && value.get<double>() <= kMaxSpeed) ||
                       (name == "seek" && value.is_number_integer());
    if (!valid) return Fail("sent a bad command '" + name.substr(0, 32) + "'");
    std::optional<std::string> error = owner_.handlers_.command ? owner_.handlers_.command(name, value)
                                                                : std::optional<std::string>("read-only viewer");
    if (error)
      Push(std::make_shared<const std::string>(json{{"type", "error"}, {"message", *error}}.dump()), Kind::kOther);
  }

  void Fail(const std::string& reason) {
    if (closing_) return;
    spdlog::warn("viewer {} {}: closing it", stats_.id, reason);
    closing_ = true;
    waiting_.clear();
    ws_.async_close(websocket::close_reason(websocket::close_code::policy_error, reason.substr(0, 120)),
                    [self = shared_from_this()](beast::error_code) { self->Gone("closed"); });
  }

  void Gone(const std::string& why) {
    if (gone_) return;
    gone_ = true;
    closing_ = true;
    spdlog::info("viewer {} gone ({}): {} frames sent, {} dropped, at most {} waiting", stats_.id, why,
                 stats_.frames_sent, stats_.frames_dropped, stats_.queue_peak);
    owner_.Closed(*this);
  }

  websocket::stream<beast::tcp_stream> ws_;
  ViewerServer& owner_;
  beast::flat_buffer input_;
  std::deque<Out> waiting_;
  Out in_flight_;
  bool writing_ = false, closing_ = false, gone_ = false;
  int selected_ = -1;
  ViewerStats stats_;
};

class ViewerServer::HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, ViewerServer& owner) : stream_(std::move(socket)), owner_(owner) {}

  void Read() {
    parser_.emplace();
    parser_->body_limit(kMaxRequestBytes);
    parser_->header_limit(kMaxRequestBytes);
    stream_.expires_after(kHttpTimeout);
    http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, size_t) {
      if (ec) return self->Shut();
      self->OnRequest();
    });
  }

 private:
  void OnRequest() {
    const auto& req = parser_->get();
    std::string target(req.target());
    target = target.substr(0, target.find('?'));
    if (websocket::is_upgrade(req)) {
      if (target != "/ws") return Respond(http::status::not_found, "text/plain", "no such WebSocket\n");
      if (owner_.viewers_.size() >= owner_.opt_.max_viewers)
        return Respond(http::status::service_unavailable, "text/plain", "too many viewers\n");
      auto viewer = std::make_shared<Viewer>(stream_.release_socket(), owner_, owner_.next_id_++);
      viewer->Start(parser_->release());
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return Respond(http::status::method_not_allowed, "text/plain", "only GET\n");
    const auto file = owner_.files_.find(target == "/" ? "/index.html" : target);
    if (file == owner_.files_.end()) return Respond(http::status::not_found, "text/plain", "not found\n");
    Respond(http::status::ok, file->second.first, file->second.second);
  }

  void Respond(http::status status, const std::string& type, const std::string& body) {
    const auto& req = parser_->get();
    response_.emplace(status, req.version());
    response_->set(http::field::server, "arena-viewer");
    response_->set(http::field::content_type, type);
    response_->set(http::field::cache_control, "no-store");
    response_->set("X-Content-Type-Options", "nosniff");
    response_->keep_alive(req.keep_alive());
    if (req.method() != http::verb::head) response_->body() = body;
    response_->content_length(body.size());
    http::async_write(stream_, *response_, [self = shared_from_this()](beast::error_code ec, size_t) {
      if (ec || !self->response_->keep_alive()) return self->Shut();
      self->Read();
    });
  }

  void Shut() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
  }

  beast::tcp_stream stream_;
  ViewerServer& owner_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::optional<http::response<http::string_body>> response_;
};

ViewerServer::ViewerServer(asio::io_context& io, ViewerOptions options, Handlers handlers)
    : opt_(std::move(options)), handlers_(std::move(handlers)), acceptor_(io), retry_timer_(io) {
  // the page: every plain file of the web folder, read once
  static const std::regex kPlainName("[A-Za-z0-9_-][A-Za-z0-9_.-]*");
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(opt_.web_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || !std::regex_match(name, kPlainName)) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::ostringstream body;
    body << in.rdbuf();
    files_["/" + name] = {ContentType(entry.path()), body.str()};
  }
  if (!files_.count("/index.html"))
    throw std::runtime_error("viewer: no index.html in " + opt_.web_dir.string() + " (the page's folder, server/web)");
  const tcp::endpoint endpoint(asio::ip::make_address(opt_.host), opt_.port);
  acceptor_.open(endpoint.protocol());
  acceptor_.set_option(tcp::acceptor::reuse_address(true));
  acceptor_.bind(endpoint);
  acceptor_.listen();
  Accept();
}

ViewerServer::~ViewerServer() = default;

uint16_t ViewerServer::port() const { return acceptor_.local_endpoint().port(); }

std::string ViewerServer::url() const {
  const std::string host = opt_.host.find(':') != std::string::npos ? "[" + opt_.host + "]" : opt_.host;
  return "http://" + host + ":" + std::to_string(port()) + "/";
}

void ViewerServer::SetMap(std::string map_message) { map_ = std::move(map_message); }

size_t ViewerServer::viewer_count() const { return viewers_.size(); }

void ViewerServer::Broadcast(std::string frame) {
  last_frame_ = std::make_shared<const std::string>(std::move(frame));
  std::map<int, std::shared_ptr<const std::string>> details;  // one per selected robot
  for (auto& [id, viewer] : std::map(viewers_)) {
    std::shared_ptr<const std::string> detail;
    if (const int robot = viewer->selected(); robot >= 0 && handlers_.detail) {
      auto& d = details[robot];
      if (!d) d = std::make_shared<const std::string>(handlers_.detail(robot));
      detail = d;
    }
    viewer->PushFrame(last_frame_, detail);
  }
}

void ViewerServer::Announce(const std::string& message) {
  const auto shared = std::make_shared<const std::string>(message);
  for (auto& [id, viewer] : std::map(viewers_)) viewer->Push(shared, Viewer::Kind::kOther);
}

void ViewerServer::StopAccepting() {
  boost::system::error_code ec;
  acceptor_.close(ec);
  retry_timer_.cancel();
}

std::vector<ViewerStats> ViewerServer::stats() const {
  std::vector<ViewerStats> all = closed_stats_;
  for (const auto& [id, viewer] : viewers_) all.push_back(viewer->stats());
  return all;
}

void ViewerServer::Accept() {
  acceptor_.async_accept([this](boost::system::error_code ec, tcp::socket socket) {
    if (!acceptor_.is_open()) return;
    if (ec) {
      // e.g. out of descriptors: retrying at once would spin
      retry_timer_.expires_after(std::chrono::milliseconds(100));
      retry_timer_.async_wait([this](boost::system::error_code e) {
        if (!e && acceptor_.is_open()) Accept();
      });
      return;
    }
    std::make_shared<HttpSession>(std::move(socket), *this)->Read();
    Accept();
  });
}

void ViewerServer::Closed(Viewer& viewer) {
  closed_stats_.push_back(viewer.stats());
  viewers_.erase(viewer.stats().id);
}

}  // namespace arena::net
