// Time that holds for days: the references and one controller step at exact run times of 1e3,
// 1e5 and 1e7 s (at 1 kHz), float against double, and both against the true values computed in
// long double. The float seconds that the loop used to pass lose this (checked below, so the
// test can tell the two apart).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "fj/control/passivity_based_controller.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/trajectory/desired_trajectory.hpp"
#include "fj/trajectory/run_time.hpp"
#include "fj/trajectory/streamed_reference.hpp"

namespace fj {
namespace {

constexpr std::uint32_t kPeriodNs = 1000000;  // 1 kHz
constexpr long double kTwoPiL = 6.283185307179586476925286766559005768L;

Tick ticks_at(double t_s) { return static_cast<Tick>(std::llround(t_s * 1e3)); }

// sin(w t + phi) for t = ticks * 1 ms, reduced in long double (64-bit mantissa).
long double true_sin(long double w, Tick ticks, long double phi) {
  const long double arg = std::fmod(w * (static_cast<long double>(ticks) * 1e-3L), kTwoPiL) + phi;
  return std::sin(arg);
}

TEST(RunTime, PhaseStepOfFloatFrequenciesIsExact) {
  for (const float w : {1.0F, 0.37F, -2.5F, 100.0F, 3.0e-5F}) {
    const long double exact =
        static_cast<long double>(w) * 1e6L * 18446744073709551616.0L / (kTwoPiL * 1e9L);
    const long double wrapped = exact - std::floor(exact / 18446744073709551616.0L) * 18446744073709551616.0L;
    const auto ref = static_cast<std::uint64_t>(std::llround(wrapped - (wrapped >= 9223372036854775808.0L ? 18446744073709551616.0L : 0.0L)));
    const std::uint64_t got = phase_step_q64(w, kPeriodNs);
    const auto diff = static_cast<std::int64_t>(got - ref);
    EXPECT_LE(std::llabs(diff), 2) << w;
    // The double path agrees to a unit or two.
    const auto dd = static_cast<std::int64_t>(phase_step_q64(static_cast<double>(w), kPeriodNs) - ref);
    EXPECT_LE(std::llabs(dd), 2) << w;
  }
}

template <class T>
DesiredTrajectory<T, 2> sinusoid() {
  DesiredTrajectory<T, 2> d = paper_trajectory<T>();
  d.sinusoid.frequency_rad_s << T(1), T(0.37F);  // one value for float and double
  d.sinusoid.phase_rad << T(0), T(0.5);
  return d;
}

TEST(RunTime, TheSinusoidKeepsItsResolutionAtLateTimes) {
  const auto d64 = sinusoid<double>();
  const auto d32 = sinusoid<float>();
  for (const double t_s : {1e3, 1e5, 1e7}) {
    const Tick k = ticks_at(t_s);
    const auto s64 = d64.sample(RunTime<double>::of_ticks(k, kPeriodNs));
    const auto s32 = d32.sample(RunTime<float>::of_ticks(k, kPeriodNs));
    for (int i = 0; i < 2; ++i) {
      const long double w = i == 0 ? 1.0L : static_cast<long double>(0.37F);
      const long double truth = static_cast<long double>(d64.sinusoid.offset_rad(i)) +
                                static_cast<long double>(d64.sinusoid.amplitude_rad(i)) *
                                    true_sin(w, k, static_cast<long double>(d64.sinusoid.phase_rad(i)));
      // double: the 64-bit phase step's rounding (half a unit, 2^-65 of a cycle, per tick).
      const double step_rounding_rad = 0.5 * static_cast<double>(k) * 6.283185307179586 / 18446744073709551616.0;
      EXPECT_NEAR(s64.q_rad(i), static_cast<double>(truth),
                  1e-12 + std::fabs(d64.sinusoid.amplitude_rad(i)) * step_rounding_rad)
          << t_s << " joint " << i;
      // float: the rounding of float's own arithmetic (2.4e-7 near pi), not of the time.
      EXPECT_NEAR(s32.q_rad(i), static_cast<double>(truth), 1e-6) << t_s << " joint " << i;
      EXPECT_NEAR(s32.dq_rad_s(i), s64.dq_rad_s(i), 1e-6) << t_s;
      EXPECT_NEAR(s32.d4q_rad_s4(i), s64.d4q_rad_s4(i), 1e-6) << t_s;
    }
    // What float seconds did: at 1e5 s a float second resolves 7.8 ms.
    if (t_s >= 1e5) {
      const auto old = d32.sample(RunTime<float>(static_cast<float>(t_s) + 0.001F));
      const auto now = d64.sample(RunTime<double>::of_ticks(k + 1, kPeriodNs));
      EXPECT_GT(std::fabs(static_cast<double>(old.q_rad(0)) - now.q_rad(0)), 1e-4) << t_s;
    }
  }
}

TEST(RunTime, ARestToRestMoveLateInARunIsResolvedFromItsOwnStart) {
  DesiredTrajectory<double, 2> d64;
  d64.kind = TrajectoryKind::kRestToRest;
  d64.rest_to_rest.start_rad << 0.2, 0.3;
  d64.rest_to_rest.goal_rad << 1.2, 1.0;
  d64.rest_to_rest.start_s = 1e5;
  d64.rest_to_rest.duration_s = 2;
  DesiredTrajectory<float, 2> d32;
  d32.kind = TrajectoryKind::kRestToRest;
  d32.rest_to_rest.start_rad = d64.rest_to_rest.start_rad.cast<float>();
  d32.rest_to_rest.goal_rad = d64.rest_to_rest.goal_rad.cast<float>();
  d32.rest_to_rest.start_s = 1e5F;
  d32.rest_to_rest.duration_s = 2.0F;
  // The same move at the start of a run: float evaluates the late move exactly as the early one.
  DesiredTrajectory<float, 2> early = d32;
  early.rest_to_rest.start_s = 0.0F;
  for (const Tick dk : {Tick{1}, Tick{777}, Tick{1999}}) {
    const Tick k = ticks_at(1e5) + dk;
    const auto a = d64.sample(RunTime<double>::of_ticks(k, kPeriodNs));
    const auto b = d32.sample(RunTime<float>::of_ticks(k, kPeriodNs));
    const auto e = early.sample(RunTime<float>::of_ticks(dk, kPeriodNs));
    const double u = static_cast<double>(dk) * 1e-3 / 2.0;
    const double expected = 0.2 + 1.0 * RestToRest<double, 2>::profile(u, 0);
    EXPECT_NEAR(a.q_rad(0), expected, 1e-12) << k;
    EXPECT_EQ(b.q_rad(0), e.q_rad(0)) << k;
    EXPECT_EQ(b.dq_rad_s(0), e.dq_rad_s(0)) << k;
    EXPECT_EQ(b.d4q_rad_s4(1), e.d4q_rad_s4(1)) << k;
    // float's own rounding of the degree-9 profile, not the time's.
    EXPECT_NEAR(b.q_rad(0), a.q_rad(0), 1e-5) << k;
  }
}

// A stream whose sender's clock reads 1e5 s: the segment index and fraction are integers.
TEST(RunTime, AStreamedReferenceLateInARunMatchesDouble) {
  StreamOptions<double> o64;
  StreamOptions<float> o32;
  o32.sample_period_s = 0.01F;
  StreamedReference<double, 1> r64(o64);
  StreamedReference<float, 1> r32(o32);
  const std::uint32_t k0 = 10000000;  // waypoint index at 1e5 s (10 ms each)
  for (std::uint32_t k = k0; k < k0 + 30; ++k) {
    const double q = std::sin(0.01 * (k - k0));
    r64.push(k, Vec<double, 1>::Constant(q));
    r32.push(k, Vec<float, 1>::Constant(static_cast<float>(q)));
  }
  for (const Tick tick : {Tick{100000000 + 120}, Tick{100000000 + 123}, Tick{100000000 + 187}}) {
    const auto a = r64.sample(RunTime<double>::of_ticks(tick, kPeriodNs));
    const auto b = r32.sample(RunTime<float>::of_ticks(tick, kPeriodNs));
    // The curve at t - 6 h: the waypoints' sinusoid to the spline's O(h^6).
    const double t_rel = static_cast<double>(tick - 100000000) * 1e-3 - 0.06;
    EXPECT_NEAR(a.q_rad(0), std::sin(t_rel), 1e-9) << tick;
    EXPECT_NEAR(b.q_rad(0), a.q_rad(0), 1e-6) << tick;
    EXPECT_NEAR(b.dq_rad_s(0), a.dq_rad_s(0), 1e-4) << tick;
  }
}

// One passivity-based step at late times: float against double, on the reference's own state.
TEST(RunTime, OnePassivityBasedStepAtLateTimesAgreesWithDouble) {
  using Arm64 = TwoLinkPlanarArm<double>;
  using Arm32 = TwoLinkPlanarArm<float>;
  const Arm64 arm = Arm64::from_physical(TwoLinkPhysicalParams<double>());
  Arm32 arm32;
  arm32.theta = arm.theta.cast<float>();
  arm32.motor_inertia_kgm2 = arm.motor_inertia_kgm2.cast<float>();
  arm32.stiffness_Nm_per_rad = arm.stiffness_Nm_per_rad.cast<float>();
  PassivityBasedGains<double, 2> g;
  g.Lambda_per_s << 20, 20;
  g.Kv_link_Nms_per_rad << 50, 50;
  g.Kv_motor_Nms_per_rad << 5, 5;
  PassivityBasedGains<float, 2> g32;
  g32.Lambda_per_s = g.Lambda_per_s.cast<float>();
  g32.Kv_link_Nms_per_rad = g.Kv_link_Nms_per_rad.cast<float>();
  g32.Kv_motor_Nms_per_rad = g.Kv_motor_Nms_per_rad.cast<float>();
  PassivityBasedController<Arm64> c64(arm, sinusoid<double>(), g, 1e-3);
  PassivityBasedController<Arm32> c32(arm32, sinusoid<float>(), g32, 1e-3F);
  ASSERT_TRUE(c64.config_status().ok());
  for (const double t_s : {1e3, 1e5, 1e7}) {
    const Tick k = ticks_at(t_s);
    const auto r = sinusoid<double>().sample(RunTime<double>::of_ticks(k, kPeriodNs));
    // The arm 10 mrad off the reference, the motors at the link angles.
    JointMeasurement<double, 2> y{r.q_rad + Vec<double, 2>::Constant(0.01), r.dq_rad_s, r.q_rad, r.dq_rad_s};
    JointMeasurement<float, 2> yf{y.ql_rad.cast<float>(), y.dql_rad_s.cast<float>(), y.qm_rad.cast<float>(),
                                  y.dqm_rad_s.cast<float>()};
    const auto u64 = c64.step(y, RunTime<double>::of_ticks(k, kPeriodNs));
    const auto u32 = c32.step(yf, RunTime<float>::of_ticks(k, kPeriodNs));
    ASSERT_EQ(u64.fault, StepFault::kNone);
    ASSERT_EQ(u32.fault, StepFault::kNone);
    for (int i = 0; i < 2; ++i)
      EXPECT_NEAR(u32.tau_Nm(i), u64.tau_Nm(i), 1e-3 * (1.0 + std::fabs(u64.tau_Nm(i)))) << t_s << " joint " << i;
  }
}

TEST(RunTime, WholePeriodNs) {
  EXPECT_EQ(whole_period_ns(0.001F), 1000000u);
  EXPECT_EQ(whole_period_ns(0.00025), 250000u);
  EXPECT_EQ(whole_period_ns(0.0), 0u);
  EXPECT_EQ(whole_period_ns(5.0), 0u);
  EXPECT_EQ(whole_period_ns(std::nan("")), 0u);
}

}  // namespace
}  // namespace fj
