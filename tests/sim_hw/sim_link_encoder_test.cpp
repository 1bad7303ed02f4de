// SimLinkEncoder: quantisation, wrap, direction, velocity, sequence counter, seeded noise and
// the fault injections, read back through the protocol's own decoder and LinkEncoderConfig.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/sim/sim_can_bus.hpp"
#include "fj/sim/sim_link_encoder.hpp"
#include "sim_hw_helpers.hpp"

namespace fj::sim {
namespace {

namespace link = protocol::link;
using fj::test::drain;
using fj::test::ideal_bus;

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct EncoderBench {
  explicit EncoderBench(const link::LinkEncoderConfig& w, const SimLinkEncoderOptions& o = {})
      : bus(ideal_bus()), host(bus.attach("host")), wire(w), encoder(bus.attach("enc"), w, o) {}

  // One frame sampled at `t_us` from the given link state, decoded by the host's decoder.
  protocol::Decoded<link::LinkEncoderState> sample(std::uint64_t t_us, double q_rad,
                                                   double dq_rad_s = 0.0) {
    bus.advance_to(t_us);
    encoder.publish_due(t_us, q_rad, dq_rad_s);
    bus.advance_to(t_us);
    const auto frames = drain(host);
    EXPECT_EQ(frames.size(), 1u) << "at " << t_us;
    if (frames.empty()) return protocol::Decoded<link::LinkEncoderState>::reject({});
    return link::decode_link_encoder_state(frames.back(), wire);
  }

  SimCanBus bus;
  SimCanEndpoint& host;
  link::LinkEncoderConfig wire;
  SimLinkEncoder encoder;
};

// Angle difference folded into [-pi, pi).
double wrapped(double a) {
  return a - kTwoPi * std::floor((a + std::numbers::pi) / kTwoPi);
}

TEST(SimLinkEncoder, QuantisationErrorIsAtMostHalfACountAcrossTheTurn) {
  const link::LinkEncoderConfig wire = single_turn_link_encoder(0x20);
  ASSERT_EQ(wire.counts_per_rev, 131'072u);
  EncoderBench b(wire);
  const double count_rad = kTwoPi / 131'072.0;
  double worst_counts = 0.0;
  for (int i = 0; i < 5'000; ++i) {
    // Irrational step: angles spread over (-4, 4) rad, beyond +-pi so the wrap is exercised.
    const double q = -4.0 + 8.0 * std::fmod(i * 0.6180339887498949, 1.0);
    const auto d = b.sample(static_cast<std::uint64_t>(i) * 1'000, q);
    ASSERT_TRUE(d.ok()) << q;
    const double err_rad = wrapped(wire.position_rad<double>(d.get()->position_counts) - q);
    worst_counts = std::max(worst_counts, std::abs(err_rad) / count_rad);
  }
  EXPECT_LE(worst_counts, 0.5 + 1e-6);
  EXPECT_GT(worst_counts, 0.45);  // rounding, not an exact or a truncating encoder
}

TEST(SimLinkEncoder, SingleTurnCountsStayInRangeAndWrapAtHalfATurnFromZero) {
  const link::LinkEncoderConfig wire = single_turn_link_encoder(0x20, 1000);
  EncoderBench b(wire);
  EXPECT_EQ(b.encoder.ideal_counts(0.0), 500);
  EXPECT_EQ(b.encoder.ideal_counts(std::numbers::pi - 0.01), 998);
  EXPECT_EQ(b.encoder.ideal_counts(std::numbers::pi + 0.01), 2);  // wrapped past cpr - 1
  EXPECT_EQ(b.encoder.ideal_counts(-std::numbers::pi + 0.01), 2);
}

TEST(SimLinkEncoder, SequenceCounterIncrementsByOnePerFrameAndWraps) {
  EncoderBench b(single_turn_link_encoder(0x21));
  for (int k = 0; k < 600; ++k) {
    const auto d = b.sample(static_cast<std::uint64_t>(k) * 1'000, 0.3);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d.get()->sequence, static_cast<std::uint8_t>(k & 0xFF)) << k;
  }
}

TEST(SimLinkEncoder, SendsOneFramePerPeriodOnItsOwnId) {
  SimLinkEncoderOptions o;
  o.period_us = 2'000;
  const link::LinkEncoderConfig wire = single_turn_link_encoder(0x22);
  SimCanBus bus(ideal_bus());
  auto& host = bus.attach("host");
  SimLinkEncoder enc(bus.attach("enc"), wire, o);
  for (std::uint64_t t = 0; t <= 100'000; t += 100) {
    bus.advance_to(t);
    enc.publish_due(t, 0.0, 0.0);
    bus.advance_to(t);
  }
  const auto frames = drain(host);
  ASSERT_EQ(frames.size(), 51u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].id, link::state_can_id(0x22));
    EXPECT_EQ(frames[i].timestamp_ticks, i * 2'000u);
  }
}

TEST(SimLinkEncoder, InvertedEncoderCountsDownAndDecodesBackToTheLinkState) {
  link::LinkEncoderConfig wire = single_turn_link_encoder(0x20);
  wire.inverted = true;
  EncoderBench b(wire);
  const auto a = b.sample(0, 0.5, 1.2346);
  const auto c = b.sample(1'000, 0.6, -0.0004);
  ASSERT_TRUE(a.ok() && c.ok());
  EXPECT_LT(c.get()->position_counts, a.get()->position_counts);
  EXPECT_NEAR(wire.position_rad<double>(a.get()->position_counts), 0.5, kTwoPi / 131'072.0);
  EXPECT_EQ(a.get()->velocity_raw, -1235);  // node's direction, 0.001 rad/s per LSB
  EXPECT_NEAR(wire.velocity_rad_s<double>(a.get()->velocity_raw), 1.2346, 0.0005);
  EXPECT_EQ(c.get()->velocity_raw, 0);
}

TEST(SimLinkEncoder, NoiseHasTheConfiguredSpreadAndRepeatsForTheSameSeed) {
  auto run = [](std::uint64_t seed) {
    SimLinkEncoderOptions o;
    o.noise_counts = 3.0;
    o.seed = seed;
    EncoderBench b(single_turn_link_encoder(0x20), o);
    std::vector<std::int32_t> counts;
    for (int k = 0; k < 5'000; ++k) {
      const auto d = b.sample(static_cast<std::uint64_t>(k) * 1'000, 0.25);
      if (d.ok()) counts.push_back(d.get()->position_counts);
    }
    return counts;
  };
  const auto counts = run(11);
  ASSERT_EQ(counts.size(), 5'000u);
  double mean = 0.0;
  for (const auto c : counts) mean += c;
  mean /= static_cast<double>(counts.size());
  double var = 0.0;
  for (const auto c : counts) var += (c - mean) * (c - mean);
  const double sd = std::sqrt(var / static_cast<double>(counts.size() - 1));
  // Rounding adds 1/12 count^2: expected sd sqrt(9 + 1/12) = 3.014; the sample sd of 5000
  // draws has a standard error of about 3 / sqrt(2 * 5000) = 0.03, so +-0.15 is 5 sigma.
  EXPECT_NEAR(sd, 3.014, 0.15);
  const double ideal = 0.25 * 131'072.0 / kTwoPi + 65'536.0;
  EXPECT_NEAR(mean, ideal, 5.0 * 3.0 / std::sqrt(5'000.0));
  EXPECT_EQ(run(11), counts);
  EXPECT_NE(run(12), counts);
}

TEST(SimLinkEncoder, GlitchJumpsForTheGivenFramesThenTheReadingReturns) {
  const link::LinkEncoderConfig wire = single_turn_link_encoder(0x20);
  EncoderBench b(wire);
  const std::int32_t clean = b.encoder.ideal_counts(0.4);
  b.encoder.glitch(3);
  for (int k = 0; k < 5; ++k) {
    const auto d = b.sample(static_cast<std::uint64_t>(k) * 1'000, 0.4);
    ASSERT_TRUE(d.ok());
    const std::int32_t expected = k < 3 ? (clean + 131'072 / 4) % 131'072 : clean;
    EXPECT_EQ(d.get()->position_counts, expected) << k;
    EXPECT_EQ(d.get()->sequence,
              static_cast<std::uint8_t>(k));  // a glitch is a wrong value, not a lost frame
  }
  EXPECT_EQ(b.encoder.counters().glitched_frames, 3u);
}

TEST(SimLinkEncoder, StopSilencesTheNodeAndStartResumesWithTheNextSequenceNumber) {
  SimCanBus bus(ideal_bus());
  auto& host = bus.attach("host");
  const link::LinkEncoderConfig wire = single_turn_link_encoder(0x20);
  SimLinkEncoder enc(bus.attach("enc"), wire, {});
  auto step = [&](std::uint64_t t) {
    bus.advance_to(t);
    enc.publish_due(t, 0.1, 0.0);
    bus.advance_to(t);
  };
  step(0);
  step(1'000);
  enc.stop();
  for (std::uint64_t t = 2'000; t <= 10'000; t += 1'000) step(t);
  EXPECT_EQ(drain(host).size(), 2u);
  enc.start();
  step(10'500);
  const auto frames = drain(host);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].timestamp_ticks, 10'500u);
  EXPECT_EQ(frames[0].data[6], 2u);
}

TEST(SimLinkEncoder, SensorErrorFlagMakesTheHostDecoderRejectTheFrame) {
  EncoderBench b(single_turn_link_encoder(0x20));
  b.encoder.set_sensor_error(true);
  const auto d = b.sample(0, 0.1);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.reason(), protocol::RejectReason::kSensorError);
  b.encoder.set_sensor_error(false);
  EXPECT_TRUE(b.sample(1'000, 0.1).ok());
}

}  // namespace
}  // namespace fj::sim
