// The lockstep frames (host_sim/include/fj/sim/hil/lockstep.hpp): round trips, the SYNC counter,
// and every malformed variant rejected; the layout check that keeps a drive off the REPORT id 0x7F0.
#include <gtest/gtest.h>

#include "fj/protocol/bus_layout.hpp"
#include "fj/sim/hil/lockstep.hpp"

namespace fj::sim::hil {
namespace {

TEST(LockstepFrames, SyncCarriesTheCiA301CounterOfItsTick) {
  EXPECT_EQ(sync_counter(0), 1);
  EXPECT_EQ(sync_counter(239), 240);
  EXPECT_EQ(sync_counter(240), 1);
  for (std::uint64_t k : {0ull, 1ull, 239ull, 240ull, 123456ull}) {
    const hal::CanFrame f = encode_sync(k);
    EXPECT_EQ(f.id, kSyncId);
    EXPECT_EQ(f.dlc, 1);
    ASSERT_TRUE(decode_sync(f).has_value());
    EXPECT_EQ(*decode_sync(f), sync_counter(k));
  }
}

TEST(LockstepFrames, MalformedSyncsAreRejected) {
  hal::CanFrame f = encode_sync(5);
  f.dlc = 0;
  EXPECT_FALSE(decode_sync(f));
  f = encode_sync(5);
  f.data[0] = 0;
  EXPECT_FALSE(decode_sync(f));
  f.data[0] = 241;
  EXPECT_FALSE(decode_sync(f));
  f = encode_sync(5);
  f.flags = hal::kCanFlagExtended;
  EXPECT_FALSE(decode_sync(f));
  f = encode_sync(5);
  f.id = kReportId;
  EXPECT_FALSE(decode_sync(f));
}

TEST(LockstepFrames, ReportsRoundTripAndMalformedOnesAreRejected) {
  for (const ReportKind kind : {ReportKind::kTickDone, ReportKind::kReady, ReportKind::kBye}) {
    const Report r{0xDEADBEEFu, LoopState::kSafeStop, kind};
    const auto d = decode_report(encode_report(r));
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->tick, r.tick);
    EXPECT_EQ(d->state, r.state);
    EXPECT_EQ(d->kind, r.kind);
  }
  hal::CanFrame f = encode_report({7, LoopState::kRun, ReportKind::kTickDone});
  f.dlc = 5;
  EXPECT_FALSE(decode_report(f));
  f = encode_report({7, LoopState::kRun, ReportKind::kTickDone});
  f.data[4] = 6;  // no such LoopState
  EXPECT_FALSE(decode_report(f));
  f = encode_report({7, LoopState::kRun, ReportKind::kTickDone});
  f.data[5] = 3;  // no such kind
  EXPECT_FALSE(decode_report(f));
  f = encode_report({7, LoopState::kRun, ReportKind::kTickDone});
  f.flags = hal::kCanFlagRtr;
  EXPECT_FALSE(decode_report(f));
}

// Node 4 (0x080 is its command 0) runs: the SYNC is told apart by its DLC. Node 0x3F's ids
// include the REPORT's 0x7F0: refused.
TEST(LockstepFrames, ALayoutWithADriveOnTheReportIdIsRefused) {
  EXPECT_TRUE(check_lockstep_layout(protocol::reference_two_joint_layout()).empty());
  protocol::BusLayout<2> l = protocol::reference_two_joint_layout();
  l.drive_node_ids[1] = 4;
  EXPECT_TRUE(check_lockstep_layout(l).empty());
  l.drive_node_ids[1] = 0x3F;
  EXPECT_NE(check_lockstep_layout(l).find("0x7F0"), std::string::npos);
}

}  // namespace
}  // namespace fj::sim::hil
