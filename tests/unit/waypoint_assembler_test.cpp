// The waypoint assembler: per-joint frames, in any order, become waypoints of the streamed
// reference, rebased to the first; incomplete, stale and repeated frames are counted and
// dropped. Through the wire format (binary32 positions) the paper's sinusoid streamed at 100 Hz
// is the on-board reference, after the look-ahead delay, to better than the 1e-6 rad the
// streamed reference is asked for. No heap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "alloc_trap.hpp"
#include "fj/protocol/waypoint_frame.hpp"
#include "fj/trajectory/desired_trajectory.hpp"
#include "fj/trajectory/waypoint_assembler.hpp"

namespace fj {
namespace {

using Ref = StreamedReference<double, 2>;
using Assembler = WaypointAssembler<double, 2>;
using protocol::waypoint::Waypoint;

StreamOptions<double> assembler_options() {
  StreamOptions<double> o;
  o.sample_period_s = 0.01;
  return o;
}

// What the loop does with a frame: encode on the host, decode on the target.
void send_frame(Assembler& a, std::uint8_t joint, std::uint32_t index, double q_rad) {
  const auto f = protocol::waypoint::encode(protocol::waypoint::kDefaultNodeId, Waypoint{joint, index, static_cast<float>(q_rad)});
  const auto d = protocol::waypoint::decode(f, protocol::waypoint::kDefaultNodeId, 2);
  ASSERT_NE(d.get(), nullptr);
  a.take(*d.get());
}

TEST(WaypointAssembler, JoinsTheJointsInAnyOrderAndRebasesToTheFirstIndex) {
  Ref ref(assembler_options());
  Assembler a(ref);
  EXPECT_TRUE(ref.starved());
  send_frame(a, 1, 5000, 0.25);
  EXPECT_EQ(ref.counters().accepted, 0u) << "half a waypoint is not a waypoint";
  send_frame(a, 0, 5000, -0.5);
  send_frame(a, 0, 5001, -0.5);
  send_frame(a, 1, 5001, 0.25);
  EXPECT_EQ(a.counters().complete, 2u);
  EXPECT_EQ(ref.counters().accepted, 2u);
  EXPECT_FALSE(ref.starved());
  // Waypoint 5000 is the reference's index 0, at run time 0 plus the look-ahead.
  const auto s = ref.sample(ref.delay_s());
  EXPECT_NEAR(s.q_rad(0), -0.5, 1e-12);
  EXPECT_NEAR(s.q_rad(1), 0.25, 1e-12);
}

TEST(WaypointAssembler, CountsAndDropsIncompleteStaleAndRepeatedFrames) {
  Ref ref(assembler_options());
  Assembler a(ref);
  send_frame(a, 0, 10, 1.0);
  send_frame(a, 0, 10, 2.0);  // joint 0 again: the first stands
  EXPECT_EQ(a.counters().repeated, 1u);
  send_frame(a, 0, 11, 1.0);  // index 11 before joint 1 of index 10: 10 is dropped
  EXPECT_EQ(a.counters().incomplete, 1u);
  send_frame(a, 1, 10, 1.0);  // too late for 10
  EXPECT_EQ(a.counters().stale, 1u);
  send_frame(a, 1, 11, 3.0);
  EXPECT_EQ(a.counters().complete, 1u);
  EXPECT_EQ(a.counters().frames, 5u);
  const auto s = ref.sample(ref.delay_s());
  EXPECT_NEAR(s.q_rad(0), 1.0, 1e-12);
  EXPECT_NEAR(s.q_rad(1), 3.0, 1e-12);
  // A complete waypoint the reference refuses (a repeat of 11) is counted there.
  send_frame(a, 0, 11, 1.0);
  send_frame(a, 1, 11, 3.0);
  EXPECT_EQ(ref.counters().duplicate, 1u);
  // A new run forgets the stream and its origin.
  a.reset();
  EXPECT_EQ(a.counters().frames, 0u);
  EXPECT_TRUE(ref.starved());
}

// The paper's sinusoid at 100 Hz through frames, joint 1 first, evaluated at 1 kHz for 10 s.
// Measured: max |reference - q_ld(t - 60 ms)| 6.9e-8 rad, the binary32 rounding of the
// positions (half an ulp is 6e-8 rad from 1 to 2 rad) through the prefilter; against 6.2e-15 rad
// with double waypoints (streamed_reference_test.cpp).
TEST(WaypointAssembler, TheSinusoidThroughTheWireFormatIsTheReferenceToBetterThanAMicroradian) {
  Ref ref(assembler_options());
  Assembler a(ref);
  const auto truth = paper_trajectory<double>();
  double worst = 0.0;
  std::uint32_t next = 0;
  test::NoHeapScope scope;
  for (int i = 0; i <= 10000; ++i) {
    const double t = i * 1e-3;
    while (next * 0.01 <= t + 0.01 + 1e-12) {  // one waypoint ahead, as fj-sim's sender
      const auto q = truth.sample(next * 0.01).q_rad;
      send_frame(a, 1, 7 + next, q(1));
      send_frame(a, 0, 7 + next, q(0));
      ++next;
    }
    const auto s = ref.sample(t);
    if (t < 0.2) continue;
    worst = std::max(worst, (s.q_rad - truth.sample(t - ref.delay_s()).q_rad).cwiseAbs().maxCoeff());
  }
  EXPECT_EQ(scope.allocations(), 0u);
  std::printf("max |reference - q_ld(t - 60 ms)| through binary32 waypoint frames: %.3g rad\n", worst);
  EXPECT_LT(worst, 1e-6);
  EXPECT_EQ(a.counters().incomplete + a.counters().stale + a.counters().repeated, 0u);
  EXPECT_EQ(ref.counters().held, 0u);
}

}  // namespace
}  // namespace fj
