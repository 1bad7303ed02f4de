// The finite Fourier reference (fj/trajectory/fourier_series.hpp): coefficients that satisfy
// the rest constraints start and end each period at rest at q0; the derivatives are those of q
// (central differences); float and double agree with the long double truth at 1e3, 1e5 and 1e7 s
// at 1 kHz (exact run times); and DesiredTrajectory dispatches to it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "fj/trajectory/desired_trajectory.hpp"
#include "fj/trajectory/fourier_series.hpp"

namespace fj {
namespace fourier_test {

constexpr std::uint32_t kPeriodNs = 1000000;  // 1 kHz
constexpr long double kTwoPiL = 6.283185307179586476925286766559005768L;

// Three joints, four harmonics, period 10 s; free coefficients chosen, the constrained ones
// (a_1 from sum a = 0; b_1, b_2 from sum l b = 0 and sum b / l = 0) solved. Values are floats
// so float and double series hold the same numbers.
template <class T>
FourierSeries<T, 3> series() {
  FourierSeries<T, 3> f;
  f.period_s = T(10);
  f.harmonics = 4;
  f.q0_rad << T(0.1F), T(-0.7F), T(1.2F);
  const float a_free[3][3] = {{0.3F, -0.2F, 0.1F}, {-0.25F, 0.15F, 0.05F}, {0.4F, 0.1F, -0.3F}};
  const float b_free[3][2] = {{0.2F, -0.1F}, {0.05F, 0.3F}, {-0.2F, 0.15F}};
  for (int i = 0; i < 3; ++i) {
    float sum_a = 0.0F;
    for (int l = 1; l < 4; ++l) {
      f.a_rad_s(i, l) = T(a_free[i][l - 1]);
      sum_a += a_free[i][l - 1];
    }
    f.a_rad_s(i, 0) = T(-sum_a);
    // b_1 + 2 b_2 = -(3 b_3 + 4 b_4) =: u;  b_1 + b_2 / 2 = -(b_3 / 3 + b_4 / 4) =: v.
    const float b3 = b_free[i][0], b4 = b_free[i][1];
    const float u = -(3.0F * b3 + 4.0F * b4), v = -(b3 / 3.0F + b4 / 4.0F);
    const float b2 = (u - v) / 1.5F;
    const float b1 = u - 2.0F * b2;
    f.b_rad_s(i, 0) = T(b1);
    f.b_rad_s(i, 1) = T(b2);
    f.b_rad_s(i, 2) = T(b3);
    f.b_rad_s(i, 3) = T(b4);
  }
  return f;
}

TEST(FourierSeries, StartsAndEndsEachPeriodAtRestAtQ0) {
  const FourierSeries<double, 3> f = series<double>();
  ASSERT_TRUE(f.validate().ok());
  for (const double t : {0.0, 10.0, 50.0}) {
    const auto s = f.sample(t);
    EXPECT_LT((s.q_rad - f.q0_rad).norm(), 1e-6) << t;
    EXPECT_LT(s.dq_rad_s.norm(), 1e-6) << t;
    EXPECT_LT(s.ddq_rad_s2.norm(), 1e-6) << t;
    const auto e = f.sample(RunTime<double>::of_ticks(static_cast<Tick>(t * 1e3), kPeriodNs));
    EXPECT_LT((e.q_rad - f.q0_rad).norm(), 1e-6) << t;
    EXPECT_LT(e.dq_rad_s.norm(), 1e-6) << t;
  }
  // It moves in between.
  EXPECT_GT((f.sample(2.5).q_rad - f.q0_rad).norm(), 0.05);
  EXPECT_GT(f.sample(2.5).dq_rad_s.norm(), 0.05);
}

TEST(FourierSeries, DerivativesAreThoseOfThePosition) {
  const FourierSeries<double, 3> f = series<double>();
  const double h = 1e-4;
  for (const double t : {0.3, 2.7, 6.1, 9.9}) {
    const auto m = f.sample(t - h), c = f.sample(t), p = f.sample(t + h);
    const double scale = 1.0 + c.d4q_rad_s4.norm();
    EXPECT_LT(((p.q_rad - m.q_rad) / (2 * h) - c.dq_rad_s).norm(), 1e-6 * scale) << t;
    EXPECT_LT(((p.dq_rad_s - m.dq_rad_s) / (2 * h) - c.ddq_rad_s2).norm(), 1e-6 * scale) << t;
    EXPECT_LT(((p.ddq_rad_s2 - m.ddq_rad_s2) / (2 * h) - c.d3q_rad_s3).norm(), 1e-6 * scale) << t;
    EXPECT_LT(((p.d3q_rad_s3 - m.d3q_rad_s3) / (2 * h) - c.d4q_rad_s4).norm(), 1e-6 * scale) << t;
    // Seconds and exact times agree.
    const auto e = f.sample(RunTime<double>::of_ticks(static_cast<Tick>(std::llround(t * 1e3)), kPeriodNs));
    EXPECT_LT((e.q_rad - c.q_rad).norm(), 1e-12) << t;
    EXPECT_LT((e.d4q_rad_s4 - c.d4q_rad_s4).norm(), 1e-10) << t;
  }
}

// q_i at t = ticks ms, in long double.
long double true_q(const FourierSeries<double, 3>& f, int i, Tick ticks) {
  const long double t = static_cast<long double>(ticks) * 1e-3L;
  const long double frac = std::fmod(t / 10.0L, 1.0L);
  const long double w = kTwoPiL / 10.0L;
  long double q = f.q0_rad(i);
  for (int l = 1; l <= f.harmonics; ++l) {
    const long double arg = kTwoPiL * std::fmod(static_cast<long double>(l) * frac, 1.0L);
    q += (static_cast<long double>(f.a_rad_s(i, l - 1)) * std::sin(arg) -
          static_cast<long double>(f.b_rad_s(i, l - 1)) * std::cos(arg)) /
         (static_cast<long double>(l) * w);
  }
  return q;
}

TEST(FourierSeries, FloatKeepsItsResolutionAtLateTimes) {
  const auto f64 = series<double>();
  const auto f32 = series<float>();
  for (const double t_s : {1e3 + 1.234, 1e5 + 3.21, 1e7 + 7.777}) {
    const auto k = static_cast<Tick>(std::llround(t_s * 1e3));
    const auto s64 = f64.sample(RunTime<double>::of_ticks(k, kPeriodNs));
    const auto s32 = f32.sample(RunTime<float>::of_ticks(k, kPeriodNs));
    for (int i = 0; i < 3; ++i) {
      const long double truth = true_q(f64, i, k);
      // double: the 64-bit phase step's rounding (half a unit, 2^-65 of a cycle, per tick), times
      // the position amplitude per radian of phase, sum_l (|a_il| + |b_il|) / w.
      const double amp = (f64.a_rad_s.row(i).cwiseAbs().sum() + f64.b_rad_s.row(i).cwiseAbs().sum()) /
                         f64.fundamental_rad_s();
      const double step_rounding_rad = 0.5 * static_cast<double>(k) * 6.283185307179586 / 18446744073709551616.0;
      EXPECT_NEAR(s64.q_rad(i), static_cast<double>(truth), 1e-12 + amp * step_rounding_rad) << t_s << " joint " << i;
      // float: its own arithmetic's rounding over four harmonics, not the time's.
      EXPECT_NEAR(s32.q_rad(i), static_cast<double>(truth), 2e-6) << t_s << " joint " << i;
      EXPECT_NEAR(s32.dq_rad_s(i), s64.dq_rad_s(i), 2e-6) << t_s;
      EXPECT_NEAR(s32.d4q_rad_s4(i), s64.d4q_rad_s4(i), 2e-6) << t_s;
    }
    // What float seconds would do: at 1e5 s a float second resolves 7.8 ms.
    if (t_s > 1e5) {
      const auto old = f32.sample(RunTime<float>(static_cast<float>(t_s)));
      EXPECT_GT(std::fabs(static_cast<double>(old.q_rad(0)) - s64.q_rad(0)), 1e-5) << t_s;
    }
  }
}

TEST(FourierSeries, CycleStepIsTheRoundedFraction) {
  // 1 ms of a 10 s cycle: 2^64 / 1e4.
  const long double exact = 18446744073709551616.0L / 1e4L;
  EXPECT_LE(std::fabs(static_cast<long double>(cycle_step_q64(10000000000ull, kPeriodNs)) - exact), 0.5L);
  // 3 ms of a 7 ms cycle, and a tick longer than the cycle (wraps: 9 ms of 7 is 2 ms).
  EXPECT_LE(std::fabs(static_cast<long double>(cycle_step_q64(7000000ull, 3000000u)) -
                      3.0L * 18446744073709551616.0L / 7.0L),
            0.5L);
  EXPECT_EQ(cycle_step_q64(7000000ull, 9000000u), cycle_step_q64(7000000ull, 2000000u));
  EXPECT_EQ(cycle_step_q64(0, kPeriodNs), 0u);
}

TEST(FourierSeries, DesiredTrajectoryDispatchesAndValidates) {
  DesiredTrajectory<float, 3> d;
  d.kind = TrajectoryKind::kFourier;
  d.fourier = series<float>();
  EXPECT_TRUE(d.validate().ok());
  const auto s = d.sample(RunTime<float>::of_ticks(2500, kPeriodNs));
  const auto r = d.fourier.sample(RunTime<float>::of_ticks(2500, kPeriodNs));
  EXPECT_EQ(s.q_rad, r.q_rad);
  d.fourier.harmonics = kFourierMaxHarmonics + 1;
  EXPECT_FALSE(d.validate().ok());
  d.fourier.harmonics = 4;
  d.fourier.period_s = 0.0F;
  EXPECT_FALSE(d.validate().ok());
  d.fourier.period_s = 10.0F;
  d.fourier.a_rad_s(1, 2) = std::nanf("");
  EXPECT_FALSE(d.validate().ok());
}

}  // namespace fourier_test
}  // namespace fj
