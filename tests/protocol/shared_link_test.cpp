// The shared-memory transport's rings: a byte stream each way, wrapping at the ring's end; full
// rings and sleeping readers flagged for doorbells; a peer's impossible counters caught.
#include "arena/protocol/shared_link.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstring>
#include <random>
#include <string>

namespace arena::protocol {
namespace {

constexpr size_t kRing = SharedLink::kRingBytes;

struct Pair {
  SharedLink server = SharedLink::Create();
  SharedLink client = SharedLink::Attach(::dup(server.fd()));
  // the region's first page, for writing it as a peer that ignores the rules would
  uint8_t* header = static_cast<uint8_t*>(::mmap(nullptr, 4096, PROT_READ | PROT_WRITE, MAP_SHARED, server.fd(), 0));
  ~Pair() { ::munmap(header, 4096); }
};

std::string Pattern(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (auto& c : s) c = char('a' + rng() % 26);
  return s;
}

// everything readable from `link`, in chunks of `chunk` bytes
std::string Drain(SharedLink& link, size_t chunk) {
  std::string got, buffer(chunk, '\0');
  while (size_t n = link.Read(buffer)) got.append(buffer.data(), n);
  return got;
}

TEST(SharedLink, CarriesABytestreamEachWayAcrossTheRingsEnd) {
  Pair p;
  // uneven writes and reads, three and a half rings' worth: positions wrap many times
  const std::string down = Pattern(3 * kRing + kRing / 2, 1), up = Pattern(3 * kRing + 777, 2);
  std::string got_down, got_up;
  size_t d = 0, u = 0;
  for (size_t step = 0; got_down.size() < down.size() || got_up.size() < up.size(); ++step) {
    const size_t piece = 1 + (step * 7919) % 300000;
    d += p.server.Write(std::string_view(down).substr(d, piece));
    u += p.client.Write(std::string_view(up).substr(u, piece));
    got_down += Drain(p.client, 1 + (step * 104729) % 200000);
    got_up += Drain(p.server, 65536);
    ASSERT_LT(step, 10000u);
  }
  EXPECT_EQ(got_down, down);
  EXPECT_EQ(got_up, up);
  EXPECT_FALSE(p.server.broken());
  EXPECT_FALSE(p.client.broken());
}

TEST(SharedLink, AFullRingTakesWhatFitsAndTheReaderIsToldToRing) {
  Pair p;
  const std::string big = Pattern(kRing + 100, 3);
  EXPECT_EQ(p.server.Write(big), kRing);
  EXPECT_EQ(p.server.Write("x"), 0u);
  EXPECT_TRUE(p.server.WaitUnlessRoom()) << "no room: the writer waits";
  std::string some(1000, '\0');
  EXPECT_EQ(p.client.Read(some), 1000u);
  EXPECT_TRUE(p.client.TakePeerWaiting()) << "room made: ring the writer";
  EXPECT_FALSE(p.client.TakePeerWaiting()) << "once";
  EXPECT_EQ(p.server.Write(std::string_view(big).substr(kRing)), 100u);
  EXPECT_FALSE(p.server.WaitUnlessRoom()) << "room left: no wait";
  EXPECT_EQ(big.substr(0, 1000) + Drain(p.client, 4096), big);
}

TEST(SharedLink, ASleepingReaderIsSeenByTheWriter) {
  Pair p;
  EXPECT_FALSE(p.server.PeerAsleep());
  EXPECT_TRUE(p.client.SleepUnlessIncoming());
  EXPECT_TRUE(p.server.PeerAsleep()) << "the writer must ring";
  p.client.Wake();
  EXPECT_FALSE(p.server.PeerAsleep()) << "a polling reader needs no doorbell";
  p.server.Write("line\n");
  EXPECT_FALSE(p.client.SleepUnlessIncoming()) << "bytes came: no sleep";
  EXPECT_FALSE(p.server.PeerAsleep());
  EXPECT_TRUE(p.client.HasIncoming());
}

// the offset in the region's first page of the 8-byte counter that holds `value` (and no other)
size_t CounterHolding(const uint8_t* page, uint64_t value) {
  size_t found = SIZE_MAX;
  for (size_t at = 0; at + 8 <= 4096; at += 8) {
    uint64_t v;
    std::memcpy(&v, page + at, 8);
    if (v == value) {
      EXPECT_EQ(found, SIZE_MAX) << "the value is in two places";
      found = at;
    }
  }
  return found;
}

TEST(SharedLink, APeersImpossibleCountersBreakTheLink) {
  Pair p;
  ASSERT_NE(p.header, MAP_FAILED);
  // the client's written counter, past what a ring can hold
  ASSERT_EQ(p.client.Write(Pattern(12345, 4)), 12345u);
  const size_t written = CounterHolding(p.header, 12345);
  ASSERT_NE(written, SIZE_MAX);
  const uint64_t too_far = 12345 + 2 * kRing;
  std::memcpy(p.header + written, &too_far, 8);
  std::string buffer(65536, '\0');
  EXPECT_EQ(p.server.Read(buffer), 0u);
  EXPECT_TRUE(p.server.broken());
  // the client's read counter, past what the server wrote
  Pair q;
  ASSERT_NE(q.header, MAP_FAILED);
  ASSERT_EQ(q.server.Write(Pattern(54321, 5)), 54321u);
  std::string some(777, '\0');
  ASSERT_EQ(q.client.Read(some), 777u);
  const size_t read = CounterHolding(q.header, 777);
  ASSERT_NE(read, SIZE_MAX);
  const uint64_t ahead = 60000;
  std::memcpy(q.header + read, &ahead, 8);
  EXPECT_EQ(q.server.Write("more"), 0u);
  EXPECT_TRUE(q.server.broken());
  // and going back
  Pair r;
  ASSERT_NE(r.header, MAP_FAILED);
  ASSERT_EQ(r.server.Write(Pattern(54321, 6)), 54321u);
  ASSERT_EQ(r.client.Read(some), 777u);
  EXPECT_EQ(r.server.Write("a"), 1u);  // the server sees 777 read
  const uint64_t back = 5;
  std::memcpy(r.header + CounterHolding(r.header, 777), &back, 8);
  EXPECT_EQ(r.server.Write("b"), 0u);
  EXPECT_TRUE(r.server.broken());
}

TEST(SharedLink, AttachRefusesWhatIsNotALink) {
  const size_t region = 4096 + 2 * kRing;
  // the right size, unsealed: the server could not trust its size
  int fd = ::memfd_create("t", MFD_ALLOW_SEALING);
  ASSERT_EQ(::ftruncate(fd, off_t(region)), 0);
  EXPECT_THROW(SharedLink::Attach(::dup(fd)), std::runtime_error);
  // sealed, but not a link (no magic)
  ASSERT_EQ(::fcntl(fd, F_ADD_SEALS, F_SEAL_SHRINK | F_SEAL_GROW), 0);
  EXPECT_THROW(SharedLink::Attach(::dup(fd)), std::runtime_error);
  ::close(fd);
  // the wrong size
  fd = ::memfd_create("t", MFD_ALLOW_SEALING);
  ASSERT_EQ(::ftruncate(fd, 4096), 0);
  EXPECT_THROW(SharedLink::Attach(fd), std::runtime_error);
  // a region the client cannot shrink under the server
  SharedLink server = SharedLink::Create();
  EXPECT_NE(::ftruncate(server.fd(), 4096), 0);
}

}  // namespace
}  // namespace arena::protocol
