#include "realtime_radio.h"

#include <spdlog/spdlog.h>

namespace arena::net {

namespace asio = boost::asio;
using asio::ip::udp;

RealtimeRadio::RealtimeRadio(asio::io_context& io, std::string broadcast_address,
                             std::function<void(int, std::string_view)> on_heard)
    : io_(io), broadcast_(asio::ip::make_address(broadcast_address)), on_heard_(std::move(on_heard)), out_(io) {
  out_.open(udp::v4());
  out_.set_option(asio::socket_base::broadcast(true));
  out_.bind(udp::endpoint(asio::ip::address_v4::any(), 0));
  out_port_ = out_.local_endpoint().port();
}

RealtimeRadio::~RealtimeRadio() { CloseAll(); }

uint16_t RealtimeRadio::Open(int session) {
  auto port = std::make_shared<Port>(io_);
  boost::system::error_code ec;
  port->socket.open(udp::v4(), ec);
  if (!ec) port->socket.set_option(udp::socket::reuse_address(true), ec);
  if (!ec) port->socket.set_option(asio::socket_base::broadcast(true), ec);
  if (!ec) port->socket.bind(udp::endpoint(asio::ip::address_v4::any(), 0), ec);
  if (ec) {
    spdlog::error("radio: cannot open a crumb port for session {}: {}", session, ec.message());
    return 0;
  }
  port->number = port->socket.local_endpoint().port();
  ports_[session] = port;
  Receive(session, port);
  return port->number;
}

void RealtimeRadio::Receive(int session, std::shared_ptr<Port> port) {
  port->socket.async_receive_from(asio::buffer(port->buffer), port->from,
                                  [this, session, port](boost::system::error_code ec, size_t n) {
                                    if (ec == asio::error::operation_aborted || !port->socket.is_open()) return;
                                    // the server's own forwards arrive here too (they are broadcast): they come from
                                    // out_
                                    if (!ec && port->from.port() != out_port_)
                                      on_heard_(session, std::string_view(port->buffer.data(), n));
                                    Receive(session, port);
                                  });
}

void RealtimeRadio::Close(int session) {
  const auto it = ports_.find(session);
  if (it == ports_.end()) return;
  boost::system::error_code ec;
  it->second->socket.close(ec);
  ports_.erase(it);
}

void RealtimeRadio::CloseAll() {
  while (!ports_.empty()) Close(ports_.begin()->first);
  boost::system::error_code ec;
  out_.close(ec);
}

void RealtimeRadio::Forward(int session, std::string_view payload, int64_t due) {
  queued_.emplace(due, std::pair{session, std::string(payload)});
}

void RealtimeRadio::Flush(int64_t tick) {
  while (!queued_.empty() && queued_.begin()->first <= tick) {
    SendNow(queued_.begin()->second.first, queued_.begin()->second.second);
    queued_.erase(queued_.begin());
  }
}

void RealtimeRadio::SendNow(int session, const std::string& payload) {
  const auto it = ports_.find(session);
  if (it == ports_.end() || !out_.is_open()) return;
  boost::system::error_code ec;
  out_.send_to(asio::buffer(payload), udp::endpoint(broadcast_, it->second->number), 0, ec);
}

}  // namespace arena::net
