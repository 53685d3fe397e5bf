#include "arena/protocol/shared_link.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace arena::protocol {

// one direction's counters, each on a cache line of its own: the writer and the reader of a
// ring poll different lines
struct SharedLink::Ring {
  alignas(64) std::atomic<uint64_t> written;  // bytes written in all, by the producer
  alignas(64) std::atomic<uint64_t> read;     // bytes read in all, by the consumer
  alignas(64) std::atomic<uint32_t> reader_asleep;
  alignas(64) std::atomic<uint32_t> writer_waiting;
};

struct SharedLink::Header {
  uint64_t magic;
  uint64_t ring_bytes;
  Ring down, up;  // server to controller, controller to server
};

namespace {

constexpr uint64_t kMagic = 0x31'6b'6e'69'6c'61'6e'72ULL;  // "rnalink1"
constexpr size_t kHeaderBytes = 4096;
constexpr size_t kRegionBytes = kHeaderBytes + 2 * SharedLink::kRingBytes;
static_assert((SharedLink::kRingBytes & (SharedLink::kRingBytes - 1)) == 0);
static_assert(std::atomic<uint64_t>::is_always_lock_free && std::atomic<uint32_t>::is_always_lock_free,
              "counters shared between processes must be lock-free");

void* Map(int fd) {
  void* base = ::mmap(nullptr, kRegionBytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  return base == MAP_FAILED ? nullptr : base;
}

// copies between a ring's bytes and a flat buffer, across the ring's end when needed
void CopyIn(char* ring, uint64_t at, const char* from, size_t n) {
  const size_t start = size_t(at & (SharedLink::kRingBytes - 1));
  const size_t first = std::min(n, SharedLink::kRingBytes - start);
  std::memcpy(ring + start, from, first);
  std::memcpy(ring, from + first, n - first);
}

void CopyOut(const char* ring, uint64_t at, char* to, size_t n) {
  const size_t start = size_t(at & (SharedLink::kRingBytes - 1));
  const size_t first = std::min(n, SharedLink::kRingBytes - start);
  std::memcpy(to, ring + start, first);
  std::memcpy(to + first, ring, n - first);
}

}  // namespace

SharedLink SharedLink::Create() {
  // the layout PROTOCOL.md gives, section 1
  static_assert(sizeof(Ring) == 256 && offsetof(Ring, read) == 64 && offsetof(Ring, reader_asleep) == 128 &&
                offsetof(Ring, writer_waiting) == 192);
  static_assert(offsetof(Header, down) == 64 && offsetof(Header, up) == 320 && sizeof(Header) <= kHeaderBytes);
  // sealed at its size: a peer cannot shrink it under the server (which would fault on access)
  const int fd = ::memfd_create("arena-link", MFD_CLOEXEC | MFD_ALLOW_SEALING);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "memfd_create");
  if (::ftruncate(fd, off_t(kRegionBytes)) != 0 ||
      ::fcntl(fd, F_ADD_SEALS, F_SEAL_SHRINK | F_SEAL_GROW | F_SEAL_SEAL) != 0) {
    const int e = errno;
    ::close(fd);
    throw std::system_error(e, std::generic_category(), "shared link region");
  }
  void* base = Map(fd);
  if (base == nullptr) {
    const int e = errno;
    ::close(fd);
    throw std::system_error(e, std::generic_category(), "mmap");
  }
  auto* h = new (base) Header{};
  h->magic = kMagic;
  h->ring_bytes = kRingBytes;
  return SharedLink(fd, base, Side::kServer);
}

SharedLink SharedLink::Attach(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0 || size_t(st.st_size) != kRegionBytes)
    throw std::runtime_error("the shared-memory region has the wrong size");
  // the size must stay: without the seal the other side could shrink it
  const int seals = ::fcntl(fd, F_GET_SEALS);
  if (seals < 0 || (seals & F_SEAL_SHRINK) == 0) throw std::runtime_error("the shared-memory region is not sealed");
  void* base = Map(fd);
  if (base == nullptr) throw std::runtime_error(std::string("mmap: ") + std::strerror(errno));
  const auto* h = static_cast<const Header*>(base);
  if (h->magic != kMagic || h->ring_bytes != kRingBytes) {
    ::munmap(base, kRegionBytes);
    throw std::runtime_error("the shared-memory region is not an Arena link of this version");
  }
  return SharedLink(fd, base, Side::kClient);
}

SharedLink::SharedLink(int fd, void* base, Side side) : fd_(fd), base_(base), side_(side) {}

SharedLink::SharedLink(SharedLink&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)),
      base_(std::exchange(o.base_, nullptr)),
      side_(o.side_),
      out_written_(o.out_written_),
      in_read_(o.in_read_),
      out_read_seen_(o.out_read_seen_),
      broken_(o.broken_) {}

SharedLink& SharedLink::operator=(SharedLink&& o) noexcept {
  if (this != &o) {
    this->~SharedLink();
    new (this) SharedLink(std::move(o));
  }
  return *this;
}

SharedLink::~SharedLink() {
  if (base_ != nullptr) ::munmap(base_, kRegionBytes);
  if (fd_ >= 0) ::close(fd_);
}

void SharedLink::ReleaseFd() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

SharedLink::Ring& SharedLink::out() const {
  auto* h = static_cast<Header*>(base_);
  return side_ == Side::kServer ? h->down : h->up;
}

SharedLink::Ring& SharedLink::in() const {
  auto* h = static_cast<Header*>(base_);
  return side_ == Side::kServer ? h->up : h->down;
}

char* SharedLink::out_bytes() const {
  return static_cast<char*>(base_) + kHeaderBytes + (side_ == Side::kServer ? 0 : kRingBytes);
}

char* SharedLink::in_bytes() const {
  return static_cast<char*>(base_) + kHeaderBytes + (side_ == Side::kServer ? kRingBytes : 0);
}

size_t SharedLink::Write(std::string_view bytes) {
  if (broken_) return 0;
  const uint64_t peer_read = out().read.load(std::memory_order_acquire);
  // the reader only moves forward, and never past what was written
  if (peer_read < out_read_seen_ || peer_read > out_written_) {
    broken_ = true;
    return 0;
  }
  out_read_seen_ = peer_read;
  const size_t room = kRingBytes - size_t(out_written_ - peer_read);
  const size_t n = std::min(room, bytes.size());
  if (n == 0) return 0;
  CopyIn(out_bytes(), out_written_, bytes.data(), n);
  out_written_ += n;
  out().written.store(out_written_, std::memory_order_release);
  return n;
}

size_t SharedLink::Read(std::span<char> to) {
  if (broken_) return 0;
  const uint64_t written = in().written.load(std::memory_order_acquire);
  if (written < in_read_ || written - in_read_ > kRingBytes) {
    broken_ = true;
    return 0;
  }
  const size_t n = std::min(size_t(written - in_read_), to.size());
  if (n == 0) return 0;
  CopyOut(in_bytes(), in_read_, to.data(), n);
  in_read_ += n;
  in().read.store(in_read_, std::memory_order_release);
  return n;
}

bool SharedLink::HasIncoming() const { return in().written.load(std::memory_order_acquire) != in_read_; }

// The sleeping and waiting marks pair a store with a load of the other side's counter; the
// seq_cst fences between them make sure that of two sides racing, at least one sees the other
// (a sleeper sees the bytes, or the writer sees the sleeper and rings).
bool SharedLink::PeerAsleep() const {
  std::atomic_thread_fence(std::memory_order_seq_cst);
  return out().reader_asleep.load(std::memory_order_relaxed) != 0;
}

bool SharedLink::SleepUnlessIncoming() {
  in().reader_asleep.store(1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_seq_cst);
  if (!HasIncoming()) return true;
  Wake();
  return false;
}

void SharedLink::Wake() { in().reader_asleep.store(0, std::memory_order_relaxed); }

bool SharedLink::WaitUnlessRoom() {
  out().writer_waiting.store(1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_seq_cst);
  if (out_written_ - out().read.load(std::memory_order_acquire) >= kRingBytes) return true;
  out().writer_waiting.store(0, std::memory_order_relaxed);
  return false;
}

bool SharedLink::TakePeerWaiting() {
  std::atomic_thread_fence(std::memory_order_seq_cst);
  if (in().writer_waiting.load(std::memory_order_relaxed) == 0) return false;
  in().writer_waiting.store(0, std::memory_order_relaxed);
  return true;
}

void SharedLink::RingDoorbell(int socket_fd) {
  // a full socket buffer holds doorbells the peer has not read yet: one more adds nothing
  const char bell = '\n';
  (void)::send(socket_fd, &bell, 1, MSG_DONTWAIT | MSG_NOSIGNAL);
}

}  // namespace arena::protocol
