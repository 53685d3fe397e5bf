#pragma once
// The radio model in realtime (README, `radio`). Realtime controllers apply whatever crumb
// datagrams UDP brings them (PROTOCOL.md section 9), so on one shared port nobody could stand
// between a sender and its receivers. With the model on, each connection gets a crumb port of
// its own in `hello`: its controller broadcasts there and listens there, the server hears it
// there too, and the server forwards each new datagram, after the model's latency, to the ports
// of the connections whose robots hear it. Controllers need no change.
// boost 1.74 asio needs std::exchange declared first
// clang-format off
#include <utility>
#include <boost/asio.hpp>
// clang-format on

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>

namespace arena::net {

class RealtimeRadio {
 public:
  /// `on_heard(session, payload)` gets each datagram a connection's controller broadcast.
  RealtimeRadio(boost::asio::io_context& io, std::string broadcast_address,
                std::function<void(int, std::string_view)> on_heard);
  ~RealtimeRadio();

  /// Opens the crumb port of a new connection; returns it (0 when none could be opened).
  uint16_t Open(int session);
  /// Closes a connection's port.
  void Close(int session);
  /// Closes every port.
  void CloseAll();

  /// Sends payload to session's port once Flush reaches tick due.
  void Forward(int session, std::string_view payload, int64_t due);
  /// Sends what is due by tick.
  void Flush(int64_t tick);

 private:
  // a connection's port; kept alive by its pending receive until that ends (cancelled on close)
  struct Port {
    explicit Port(boost::asio::io_context& io) : socket(io) {}
    boost::asio::ip::udp::socket socket;
    uint16_t number = 0;
    std::array<char, 65536> buffer;
    boost::asio::ip::udp::endpoint from;
  };
  void Receive(int session, std::shared_ptr<Port> port);
  void SendNow(int session, const std::string& payload);

  boost::asio::io_context& io_;
  boost::asio::ip::address broadcast_;
  std::function<void(int, std::string_view)> on_heard_;
  boost::asio::ip::udp::socket out_;  // forwards leave from here: its port tells them from a controller's
  uint16_t out_port_ = 0;
  std::map<int, std::shared_ptr<Port>> ports_;
  std::multimap<int64_t, std::pair<int, std::string>> queued_;  // due tick -> (session, payload)
};

}  // namespace arena::net
