#pragma once
// The shared-memory transport (PROTOCOL.md, "Shared memory"): the same JSON lines as on the
// socket, through two single-producer single-consumer byte rings in one memory region. The
// server creates the region (a sealed memfd) and hands it to the controller with the welcome,
// over their Unix-domain socket, which stays open: it carries doorbells (any byte: "look at the
// rings") for a side that sleeps, and its closing ends the connection. Nothing here trusts the
// peer: its counters are checked before a byte is read, and a wrong one marks the link broken.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace arena::protocol {

class SharedLink {
 public:
  enum class Side { kServer, kClient };
  static constexpr size_t kRingBytes = size_t(1) << 20;  ///< each direction; a power of two
  /// How long a side polls its ring (yielding the core between polls) before it sleeps until a
  /// doorbell, in lockstep (bench/README.md, "The shared-memory transport").
  static constexpr double kSpinSeconds = 0.002;

  /// The server's end of a new region; throws std::system_error when the OS refuses.
  static SharedLink Create();
  /// The controller's end of the region behind `fd` (which it keeps); throws std::runtime_error
  /// when `fd` is not such a region.
  static SharedLink Attach(int fd);

  SharedLink(SharedLink&& other) noexcept;
  SharedLink& operator=(SharedLink&& other) noexcept;
  SharedLink(const SharedLink&) = delete;
  SharedLink& operator=(const SharedLink&) = delete;
  ~SharedLink();

  /// The region's descriptor (to send to the peer), -1 once Release()d.
  int fd() const { return fd_; }
  /// Closes the descriptor; the mapping stays.
  void ReleaseFd();

  /// Copies as much of `bytes` as the outgoing ring has room for; returns the bytes taken.
  size_t Write(std::string_view bytes);
  /// Moves up to out.size() bytes from the incoming ring into `out`; returns the bytes moved.
  size_t Read(std::span<char> out);
  /// Whether the incoming ring holds unread bytes (one load: for polling loops).
  bool HasIncoming() const;

  /// After Write: whether the peer sleeps on its socket and needs a doorbell to see the bytes.
  bool PeerAsleep() const;
  /// Before sleeping on the socket: marks this side asleep; false (and awake again) when bytes
  /// arrived meanwhile. A peer that writes after this sees the mark and rings.
  bool SleepUnlessIncoming();
  /// Marks this side awake (polling): the peer need not ring.
  void Wake();
  /// After a Write that did not take everything: marks this side waiting for room; false (and
  /// not waiting) when room appeared meanwhile.
  bool WaitUnlessRoom();
  /// After Read: whether the peer waits for room (the mark is cleared): ring its doorbell.
  bool TakePeerWaiting();

  /// Sends a doorbell on `socket_fd` without blocking.
  static void RingDoorbell(int socket_fd);

  /// Set when the peer wrote a counter no correct peer can write; the link is then unusable.
  bool broken() const { return broken_; }

 private:
  struct Ring;
  struct Header;
  SharedLink(int fd, void* base, Side side);
  Ring& out() const;
  Ring& in() const;
  char* out_bytes() const;
  char* in_bytes() const;

  int fd_ = -1;
  void* base_ = nullptr;
  Side side_ = Side::kServer;
  // this side's own counters: the shared copies are only ever written from these
  uint64_t out_written_ = 0, in_read_ = 0;
  uint64_t out_read_seen_ = 0;  // the peer's read counter as last checked: it never goes back
  bool broken_ = false;
};

}  // namespace arena::protocol
