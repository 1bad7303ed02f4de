// SimCanBus: delivery to every other endpoint after transmission and latency, arbitration and
// serialisation, the seeded loss process, queue limits, bus-off and recovery, silence windows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "fj/sim/can_frame_bits.hpp"
#include "fj/sim/sim_can_bus.hpp"
#include "sim_hw_helpers.hpp"

namespace fj::sim {
namespace {

using fj::test::data_frame;
using fj::test::drain;
using fj::test::ideal_bus;
using hal::IoResult;

TEST(SimCanBus, DeliversToEveryOtherEndpointAfterTheLatencyAndNeverToTheSender) {
  SimCanBusOptions o = ideal_bus();
  o.latency_us = 250;
  SimCanBus bus(o);
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  auto& c = bus.attach("c");
  ASSERT_EQ(a.send(data_frame(0x123, 8, 0xAB)), IoResult::kOk);
  bus.advance_to(249);
  EXPECT_EQ(b.rx_pending(), 0u);
  EXPECT_EQ(c.rx_pending(), 0u);
  bus.advance_to(250);
  for (SimCanEndpoint* rx : {&b, &c}) {
    const auto got = drain(*rx);
    ASSERT_EQ(got.size(), 1u) << rx->name();
    EXPECT_TRUE(hal::same_on_wire(got[0], data_frame(0x123, 8, 0xAB)));
    EXPECT_EQ(got[0].timestamp_ticks, 250u);
  }
  EXPECT_TRUE(drain(a).empty());
  EXPECT_EQ(a.counters().frames_sent, 1u);
  EXPECT_EQ(b.counters().frames_delivered, 1u);
  EXPECT_EQ(a.counters().frames_delivered, 0u);
}

TEST(SimCanBus, SerialisedFrameArrivesAtItsEndOfFramePlusLatency) {
  SimCanBusOptions o = ideal_bus();
  o.bitrate_bps = 1e6;
  o.latency_us = 20;
  SimCanBus bus(o);
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  ASSERT_EQ(a.send(data_frame(0x009, 8)), IoResult::kOk);
  bus.advance_to(154);  // 135 bit times at 1 Mbit/s + 20 us
  EXPECT_EQ(b.rx_pending(), 0u);
  bus.advance_to(155);
  const auto got = drain(b);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].timestamp_ticks, 155u);
  EXPECT_EQ(bus.wire_busy_us(), 135u);
}

TEST(SimCanBus, ArbitrationSendsTheLowestIdFirstAndFramesFollowBackToBack) {
  SimCanBusOptions o = ideal_bus();
  o.bitrate_bps = 1e6;
  SimCanBus bus(o);
  auto& link = bus.attach("link");
  auto& drive = bus.attach("drive");
  auto& host = bus.attach("host");
  auto& observer = bus.attach("observer");
  ASSERT_EQ(link.send(data_frame(0x401, 8)), IoResult::kOk);
  ASSERT_EQ(host.send(data_frame(0x00E, 4)), IoResult::kOk);
  ASSERT_EQ(drive.send(data_frame(0x009, 8)), IoResult::kOk);
  bus.advance_to(1000);
  const auto got = drain(observer);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].id, 0x009u);
  EXPECT_EQ(got[0].timestamp_ticks, 135u);
  EXPECT_EQ(got[1].id, 0x00Eu);
  EXPECT_EQ(got[1].timestamp_ticks, 135u + 95u);
  EXPECT_EQ(got[2].id, 0x401u);
  EXPECT_EQ(got[2].timestamp_ticks, 135u + 95u + 135u);
}

TEST(SimCanBus, FrameSentAtTheCurrentTimeWaitsForTheNextAdvanceToArbitrate) {
  // A lower id sent later at the same instant must still win: arbitration at t happens only
  // once every node had its chance to queue at t.
  SimCanBusOptions o = ideal_bus();
  o.bitrate_bps = 1e6;
  SimCanBus bus(o);
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  auto& observer = bus.attach("observer");
  ASSERT_EQ(a.send(data_frame(0x300, 0)), IoResult::kOk);
  bus.advance_to(0);
  ASSERT_EQ(b.send(data_frame(0x100, 0)), IoResult::kOk);
  bus.advance_to(500);
  const auto got = drain(observer);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].id, 0x100u);
  EXPECT_EQ(got[1].id, 0x300u);
}

// Which of `n` frames (payload = index) a receiver got, for one seed.
std::vector<bool> received_pattern(std::uint64_t seed, double p, int n) {
  SimCanBusOptions o = ideal_bus(seed);
  o.drop_probability = p;
  SimCanBus bus(o);
  auto& tx = bus.attach("tx");
  auto& rx = bus.attach("rx");
  std::vector<bool> got(static_cast<std::size_t>(n), false);
  for (int i = 0; i < n; ++i) {
    hal::CanFrame f = data_frame(0x10, 2);
    f.data[0] = static_cast<std::uint8_t>(i & 0xFF);
    f.data[1] = static_cast<std::uint8_t>(i >> 8);
    EXPECT_EQ(tx.send(f), IoResult::kOk);
    bus.advance_to(static_cast<std::uint64_t>(i) * 10);
    for (const auto& r : drain(rx))
      got[static_cast<std::size_t>(r.data[0] | (r.data[1] << 8))] = true;
  }
  EXPECT_EQ(tx.counters().frames_dropped + rx.counters().frames_delivered,
            static_cast<std::uint64_t>(n));
  return got;
}

TEST(SimCanBus, DropsAtTheSeededRateAndIdenticallyForTheSameSeed) {
  constexpr int kFrames = 10'000;
  constexpr double kP = 0.10;
  const std::vector<bool> first = received_pattern(42, kP, kFrames);
  int lost = 0;
  for (const bool g : first) lost += g ? 0 : 1;
  // Binomial(10000, 0.1): mean 1000, sd 30; a 5 sd band fails a fair process ~6e-7 of the time.
  const double sd = std::sqrt(kFrames * kP * (1.0 - kP));
  EXPECT_NEAR(lost, kFrames * kP, 5.0 * sd);
  EXPECT_EQ(received_pattern(42, kP, kFrames), first);
  EXPECT_NE(received_pattern(43, kP, kFrames), first);
}

TEST(SimCanBus, CountsAnOverrunForEveryFrameThatFindsTheReceiveQueueFull) {
  SimCanBusOptions o = ideal_bus();
  o.rx_queue_depth = 4;
  SimCanBus bus(o);
  auto& tx = bus.attach("tx");
  auto& rx = bus.attach("rx");
  for (std::uint8_t i = 0; i < 10; ++i) ASSERT_EQ(tx.send(data_frame(0x20, 1, i)), IoResult::kOk);
  bus.advance_to(1);
  EXPECT_EQ(rx.rx_overrun_count(), 6u);
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 4u);
  for (std::uint8_t i = 0; i < 4; ++i) EXPECT_EQ(got[i].data[0], i);  // the oldest are kept
}

TEST(SimCanBus, SendReturnsBusyWhenTheTransmitQueueIsFullAndErrorForAMalformedFrame) {
  SimCanBusOptions o = ideal_bus();
  o.bitrate_bps = 1e6;
  o.tx_queue_depth = 2;
  SimCanBus bus(o);
  auto& tx = bus.attach("tx");
  bus.attach("rx");
  EXPECT_EQ(tx.send(data_frame(0x20, 8)), IoResult::kOk);
  EXPECT_EQ(tx.send(data_frame(0x21, 8)), IoResult::kOk);
  EXPECT_EQ(tx.send(data_frame(0x22, 8)), IoResult::kBusy);
  EXPECT_EQ(tx.send(data_frame(0x23, 9)), IoResult::kError);  // DLC 9: not a classic frame
  EXPECT_EQ(tx.counters().tx_busy, 1u);
  EXPECT_EQ(tx.counters().tx_errors, 1u);
  bus.advance_to(1);  // the first frame starts at 0; the queue has room again
  EXPECT_EQ(tx.send(data_frame(0x22, 8)), IoResult::kOk);
}

TEST(SimCanBus, BusOffRefusesTrafficUntilRecoveryIsRequestedAndItsDelayHasPassed) {
  SimCanBus bus(ideal_bus());
  auto& a = bus.attach("a");
  auto& b = bus.attach("b");
  bus.advance_to(1000);
  ASSERT_EQ(a.send(data_frame(0x30, 1)), IoResult::kOk);  // queued, then aborted by bus-off
  bus.set_bus_off(a, true);
  EXPECT_EQ(a.bus_state(), hal::BusState::kBusOff);
  EXPECT_GE(a.tx_error_count(), 256u);
  EXPECT_EQ(a.counters().tx_aborted, 1u);
  EXPECT_EQ(a.send(data_frame(0x30, 1)), IoResult::kError);
  ASSERT_EQ(b.send(data_frame(0x31, 1)), IoResult::kOk);
  bus.advance_to(1100);
  EXPECT_EQ(a.rx_pending(), 0u);  // a bus-off controller receives nothing
  EXPECT_EQ(a.counters().rx_missed_bus_off, 1u);
  EXPECT_EQ(b.rx_pending(), 0u);  // and the aborted frame never went out

  EXPECT_EQ(a.request_bus_off_recovery(), IoResult::kOk);
  EXPECT_EQ(a.request_bus_off_recovery(), IoResult::kBusy);
  bus.advance_to(1100 + 1407);
  EXPECT_EQ(a.bus_state(), hal::BusState::kBusOff);
  EXPECT_EQ(a.send(data_frame(0x30, 1)), IoResult::kError);
  bus.advance_to(1100 + 1408);
  EXPECT_EQ(a.bus_state(), hal::BusState::kErrorActive);
  EXPECT_EQ(a.tx_error_count(), 0u);
  EXPECT_EQ(a.send(data_frame(0x30, 1)), IoResult::kOk);
  bus.advance_to(3000);
  EXPECT_EQ(b.rx_pending(), 1u);
  EXPECT_EQ(a.request_bus_off_recovery(), IoResult::kOk);  // not bus-off: nothing to do
}

TEST(SimCanBus, InjectedErrorCountsAtOrAbove128ReportErrorPassive) {
  SimCanBus bus(ideal_bus());
  auto& a = bus.attach("a");
  bus.set_error_counts(a, 127, 0);
  EXPECT_EQ(a.bus_state(), hal::BusState::kErrorActive);
  bus.set_error_counts(a, 127, 128);
  EXPECT_EQ(a.bus_state(), hal::BusState::kErrorPassive);
  EXPECT_EQ(a.rx_error_count(), 128u);
}

TEST(SimCanBus, SilenceLosesEveryFrameTransmittedInsideTheWindow) {
  SimCanBus bus(ideal_bus());
  auto& tx = bus.attach("tx");
  auto& rx = bus.attach("rx");
  bus.silence(100, 200);
  std::vector<std::uint64_t> arrivals;
  for (std::uint64_t t = 0; t <= 300; t += 10) {
    bus.advance_to(t);
    ASSERT_EQ(tx.send(data_frame(0x40, 0)), IoResult::kOk);
    bus.advance_to(t);
    for (const auto& f : drain(rx)) arrivals.push_back(f.timestamp_ticks);
  }
  ASSERT_EQ(arrivals.size(), 31u - 10u);
  for (const std::uint64_t t : arrivals) EXPECT_TRUE(t < 100 || t >= 200) << t;
  EXPECT_EQ(tx.counters().frames_dropped, 10u);
}

TEST(SimCanBus, JitterStaysInItsRangeKeepsArrivalOrderAndRepeatsForTheSameSeed) {
  auto run = [](std::uint64_t seed) {
    SimCanBusOptions o = ideal_bus(seed);
    o.latency_us = 100;
    o.latency_jitter_us = 50;
    SimCanBus bus(o);
    auto& tx = bus.attach("tx");
    auto& rx = bus.attach("rx");
    std::vector<std::uint64_t> delays;
    for (std::uint64_t t = 0; t < 200'000; t += 1000) {
      bus.advance_to(t);
      hal::CanFrame f = data_frame(0x50, 0);
      EXPECT_EQ(tx.send(f), IoResult::kOk);
      bus.advance_to(t + 999);
      const auto got = drain(rx);
      EXPECT_EQ(got.size(), 1u);
      if (!got.empty()) delays.push_back(got[0].timestamp_ticks - t);
    }
    return delays;
  };
  const auto delays = run(7);
  std::uint64_t lo = 1000, hi = 0;
  for (const auto d : delays) {
    lo = d < lo ? d : lo;
    hi = d > hi ? d : hi;
  }
  EXPECT_GE(lo, 100u);
  EXPECT_LE(hi, 150u);
  EXPECT_GT(hi - lo, 40u);  // the draw actually spreads over the range
  EXPECT_EQ(run(7), delays);
  EXPECT_NE(run(8), delays);
}

TEST(SimCanBus, AcceptanceFilterAndTransmitOnlyEndpointsSeeOnlyWhatTheyAccept) {
  SimCanBus bus(ideal_bus());
  auto& tx = bus.attach("tx");
  auto& node3 = bus.attach("node3");
  auto& deaf = bus.attach("deaf");
  auto& all = bus.attach("all");
  bus.set_acceptance_filter(node3, 3u << 5, 0x3Fu << 5);
  bus.set_receive_enabled(deaf, false);
  for (const std::uint32_t id : {0x061u, 0x06Eu, 0x02Eu, 0x401u})
    ASSERT_EQ(tx.send(data_frame(id, 0)), IoResult::kOk);
  bus.advance_to(0);
  const auto got = drain(node3);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].id, 0x061u);
  EXPECT_EQ(got[1].id, 0x06Eu);
  EXPECT_EQ(deaf.rx_pending(), 0u);
  EXPECT_EQ(deaf.rx_overrun_count(), 0u);
  EXPECT_EQ(all.rx_pending(), 4u);
}

TEST(SimCanBus, VirtualTimeNeverGoesBack) {
  SimCanBus bus(ideal_bus());
  bus.advance_to(10);
  EXPECT_THROW(bus.advance_to(9), std::logic_error);
  SimCanBusOptions bad = ideal_bus();
  bad.drop_probability = 1.5;
  EXPECT_THROW(SimCanBus{bad}, std::invalid_argument);
}

TEST(SimCanBus, WorstCaseFrameBitsMatchTheProtocolDocument) {
  EXPECT_EQ(worst_case_frame_bits(data_frame(0x1, 0)), 55u);
  EXPECT_EQ(worst_case_frame_bits(data_frame(0x1, 4)), 95u);
  EXPECT_EQ(worst_case_frame_bits(data_frame(0x1, 8)), 135u);
  hal::CanFrame ext = data_frame(0x1234, 8);
  ext.flags = hal::kCanFlagExtended;
  EXPECT_EQ(worst_case_frame_bits(ext), 54u + 64u + 13u + (54u + 64u - 1u) / 4u);
  hal::CanFrame standard = data_frame(0x123, 0);
  hal::CanFrame extended_same_base = data_frame(0x123u << 18, 0);
  extended_same_base.flags = hal::kCanFlagExtended;
  EXPECT_LT(arbitration_key(standard), arbitration_key(extended_same_base));
}

}  // namespace
}  // namespace fj::sim
