#include "crumb_relay.h"

#include <gtest/gtest.h>

#include "arena/protocol/codec.h"

namespace arena::net {
namespace {

using protocol::Crumb;
using protocol::CrumbDatagram;
using protocol::DatagramId;

CrumbDatagram Datagram(const std::string& run, int sender, uint32_t seq, std::vector<Crumb> crumbs = {{1, 2, 0.5, 0}}) {
  return CrumbDatagram{run, sender, seq, 0, 1, std::move(crumbs)};
}

// a datagram as a joined client sends it: signed with the run's key
std::string Signed(const CrumbRelay& relay, const CrumbDatagram& datagram) {
  return protocol::SignDatagram(protocol::EncodeDatagram(datagram), relay.crumb_key());
}

TEST(CrumbRelay, StoresDatagramsOfItsRunAndCountsTheRest) {
  CrumbRelay relay("run1");
  relay.Hear(Signed(relay, Datagram("run1", 0, 0)));
  relay.Hear(Signed(relay, Datagram("other", 0, 1)));
  relay.Hear(protocol::SignDatagram("{not json}", relay.crumb_key()));
  relay.Hear(protocol::EncodeDatagram(Datagram("run1", 0, 2)));  // unsigned
  relay.Hear(Signed(relay, Datagram("run1", 0, 0)));             // a second copy is heard, kept once
  EXPECT_EQ(relay.stored(), 1u);
  EXPECT_EQ(relay.stats().datagrams_heard, 2u);
  EXPECT_EQ(relay.stats().foreign, 1u);
  EXPECT_EQ(relay.stats().malformed, 1u);
  EXPECT_EQ(relay.stats().unauthenticated, 1u);
  EXPECT_EQ(relay.stats().crumbs, 1u);
}

TEST(CrumbRelay, EachRunDrawsItsOwnKey) {
  const CrumbRelay a("r"), b("r");
  EXPECT_TRUE(protocol::IsCrumbKey(a.crumb_key()));
  EXPECT_NE(a.crumb_key(), b.crumb_key());
  EXPECT_EQ(CrumbRelay("r", 8, std::string(64, 'c')).crumb_key(), std::string(64, 'c'));
}

TEST(CrumbRelay, DatagramsSignedWithAnotherKeyAreNotHeard) {
  CrumbRelay relay("r");
  relay.Hear(protocol::SignDatagram(protocol::EncodeDatagram(Datagram("r", 0, 0)), std::string(64, '0')));
  std::string tampered = Signed(relay, Datagram("r", 0, 1, {{1, 2, 0.5, 0}}));
  tampered.replace(tampered.find("[1,2,"), 5, "[9,2,");
  relay.Hear(tampered);
  EXPECT_EQ(relay.stored(), 0u);
  EXPECT_EQ(relay.stats().unauthenticated, 2u);
  EXPECT_EQ(relay.stats().datagrams_heard, 0u);
}

TEST(CrumbRelay, TheOwnersAnnouncedCopyOverrulesADifferentOneHeardFirst) {
  CrumbRelay relay("r");
  relay.Hear(Signed(relay, Datagram("r", 0, 1, {{5, 5, 0, 0}})));  // another key holder's version, first
  relay.Announce(0, {Datagram("r", 0, 1, {{6, 6, 0, 0}})});
  relay.Hear(Signed(relay, Datagram("r", 0, 1, {{7, 7, 0, 0}})));  // and one after the announcement
  EXPECT_EQ(relay.stats().overruled, 1u);
  EXPECT_EQ(relay.stats().rejected_copies, 0u);
  relay.AdvanceDue();
  EXPECT_EQ(std::vector<DatagramId>(relay.due().begin(), relay.due().end()), (std::vector<DatagramId>{{0, 1}}));
  const auto reply = relay.Fetch(std::vector<DatagramId>{{0, 1}});
  ASSERT_EQ(reply.items.size(), 1u);
  EXPECT_EQ(reply.items[0], Datagram("r", 0, 1, {{6, 6, 0, 0}})) << "the owner's copy is the datagram";
}

TEST(CrumbRelay, AnnouncedCopiesBecomeDueNextTickInIdOrder) {
  CrumbRelay relay("r");
  relay.Announce(2, {Datagram("r", 2, 5), Datagram("r", 2, 4)});
  relay.Announce(1, {Datagram("r", 1, 9)});
  EXPECT_TRUE(relay.due().empty()) << "nothing is due before the tick advances";
  relay.AdvanceDue();
  const std::vector<DatagramId> want = {{1, 9}, {2, 4}, {2, 5}};
  EXPECT_EQ(std::vector<DatagramId>(relay.due().begin(), relay.due().end()), want);
  relay.AdvanceDue();
  EXPECT_TRUE(relay.due().empty()) << "a due set lasts one tick";
  EXPECT_EQ(relay.stored(), 3u);
}

TEST(CrumbRelay, RefusesCopiesThatAreNotTheSendersOwnOrAnnouncedBefore) {
  CrumbRelay relay("r");
  relay.Hear(Signed(relay, Datagram("r", 0, 1, {{5, 5, 0, 0}})));
  relay.Announce(0, {Datagram("x", 0, 0)});  // another run
  relay.Announce(0, {Datagram("r", 3, 0)});  // another robot's id
  relay.Announce(0, {Datagram("r", 0, 2)});
  relay.Announce(0, {Datagram("r", 0, 2)});  // announced twice
  EXPECT_EQ(relay.stats().rejected_copies, 3u);
  relay.AdvanceDue();
  EXPECT_EQ(std::vector<DatagramId>(relay.due().begin(), relay.due().end()), (std::vector<DatagramId>{{0, 2}}));
  // the same version as the one heard is accepted
  relay.Announce(0, {Datagram("r", 0, 1, {{5, 5, 0, 0}})});
  EXPECT_EQ(relay.stats().rejected_copies, 3u);
  EXPECT_EQ(relay.stats().overruled, 0u);
}

TEST(CrumbRelay, FetchAnswersWhatItHoldsWithinOneLine) {
  CrumbRelay relay("r");
  std::vector<Crumb> many(200, Crumb{12.345678, 6.54321, 1.2345678, 3.25});
  for (uint32_t seq = 0; seq < 40; ++seq) relay.Announce(0, {Datagram("r", 0, seq, many)});
  std::vector<DatagramId> ids;
  for (uint32_t seq = 0; seq < 40; ++seq) ids.push_back({0, seq});
  ids.insert(ids.begin(), DatagramId{7, 7});  // unknown ids are skipped
  const protocol::Datagrams reply = relay.Fetch(ids);
  ASSERT_FALSE(reply.items.empty());
  EXPECT_LT(reply.items.size(), 40u) << "40 datagrams of 200 crumbs do not fit in one line";
  EXPECT_EQ(reply.items.front(), Datagram("r", 0, 0, many));
  EXPECT_LE(protocol::Encode(protocol::ServerMessage(reply)).size(), protocol::kMaxLineBytes);
  EXPECT_EQ(relay.stats().fetches, 1u);
}

TEST(CrumbRelay, LiveCrumbsAreTheReceivedOnesForTheirLifetime) {
  CrumbRelay relay("r");
  relay.Announce(0, {Datagram("r", 0, 0, {{1, 1, 0, 0.0}, {2, 2, 0, 5.0}})});
  EXPECT_TRUE(relay.LiveCrumbs(20.0).empty()) << "announced, not yet sent to the controllers";
  relay.Published(10.0);
  relay.Announce(1, {Datagram("r", 1, 0, {{3, 3, 0.25, 10.0}})});
  relay.Published(12.0);
  EXPECT_EQ(relay.LiveCrumbs(20.0).size(), 3u);
  relay.Published(29.9);
  EXPECT_EQ(relay.LiveCrumbs(20.0).size(), 3u) << "the lifetime counts from the receipt, not the drop";
  EXPECT_EQ(relay.LiveCrumbs(20.0, true).size(), 1u) << "from the drop: only the crumb of 10 s lives at 29.9 s";
  relay.Published(30.0);
  const auto live = relay.LiveCrumbs(20.0);
  ASSERT_EQ(live.size(), 1u);
  EXPECT_EQ(live[0].heading_rad, 0.25);
  relay.Published(32.0);
  EXPECT_TRUE(relay.LiveCrumbs(20.0).empty());
}

TEST(CrumbRelay, DatagramsAreForgottenWithTheirCrumbs) {
  CrumbRelay relay("r");
  relay.Expire(10.0, 20.0);
  relay.Announce(0, {Datagram("r", 0, 0, {{1, 1, 0, 0.0}})});   // old crumbs, arrived at 10 s
  relay.Announce(0, {Datagram("r", 0, 1, {{1, 1, 0, 25.0}})});  // a crumb of 25 s
  relay.Expire(29.0, 20.0);
  EXPECT_EQ(relay.stored(), 2u) << "the first arrived 19 s ago";
  relay.Expire(31.0, 20.0);
  EXPECT_EQ(relay.stored(), 1u);
  EXPECT_TRUE(relay.Fetch(std::vector<DatagramId>{{0, 0}}).items.empty());
  EXPECT_EQ(relay.Fetch(std::vector<DatagramId>{{0, 1}}).items.size(), 1u);
  relay.Expire(46.0, 20.0);
  EXPECT_EQ(relay.stored(), 0u);
  EXPECT_EQ(relay.stats().expired, 2u);
}

TEST(CrumbRelay, AtItsCapTheOldestDatagramMakesRoom) {
  CrumbRelay relay("r", 3);
  for (uint32_t seq = 0; seq < 5; ++seq) relay.Hear(Signed(relay, Datagram("r", 1, seq, {{double(seq), 0, 0, 1e9}})));
  EXPECT_EQ(relay.stored(), 3u);
  EXPECT_EQ(relay.stats().evicted, 2u);
  EXPECT_TRUE(relay.Fetch(std::vector<DatagramId>{{1, 1}}).items.empty());
  EXPECT_EQ(relay.Fetch(std::vector<DatagramId>{{1, 2}, {1, 4}}).items.size(), 2u);
  relay.Published(1e9);
  const auto live = relay.LiveCrumbs(20.0);
  ASSERT_EQ(live.size(), 3u);
  EXPECT_EQ(live[0].position_m.x(), 2.0) << "drawn in arrival order";
}

}  // namespace
}  // namespace arena::net
