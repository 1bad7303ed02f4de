// Trajectory derivatives against finite differences; the C^4 move is at rest at both ends.
#include <gtest/gtest.h>

#include "fj/trajectory/desired_trajectory.hpp"

namespace fj {
namespace {

using R2 = RestToRest<double, 2>;

template <int N>
Vec<double, N> deriv(const TrajectorySample<double, N>& s, int k) {
  switch (k) {
    case 0: return s.q_rad;
    case 1: return s.dq_rad_s;
    case 2: return s.ddq_rad_s2;
    case 3: return s.d3q_rad_s3;
    default: return s.d4q_rad_s4;
  }
}

template <int N>
void check_against_finite_differences(const DesiredTrajectory<double, N>& d, double t0, double t1) {
  const double h = 1e-5;
  for (double t = t0; t <= t1; t += (t1 - t0) / 37) {
    const auto a = d.sample(t - h), b = d.sample(t + h), c = d.sample(t);
    for (int k = 0; k < 4; ++k) {
      const Vec<double, N> fd = (deriv(b, k) - deriv(a, k)) / (2 * h);
      const double scale = 1.0 + deriv(c, k + 1).cwiseAbs().maxCoeff();
      EXPECT_LT((fd - deriv(c, k + 1)).cwiseAbs().maxCoeff(), 1e-6 * scale)
          << "derivative " << k + 1 << " at t=" << t;
    }
  }
}

TEST(PaperTrajectory, MatchesThePaperAndItsDerivativesAgreeWithFiniteDifferences) {
  const auto d = paper_trajectory<double>();
  const auto s = d.sample(0.7);
  EXPECT_NEAR(s.q_rad(0), 1.0 - 0.5 * std::sin(0.7), 1e-15);
  EXPECT_NEAR(s.q_rad(1), 1.2 - 0.4 * std::sin(0.7), 1e-15);
  check_against_finite_differences<2>(d, 0.0, 20.0);
}

DesiredTrajectory<double, 2> move() {
  DesiredTrajectory<double, 2> d;
  d.kind = TrajectoryKind::kRestToRest;
  d.rest_to_rest.start_rad << 0.2, -0.3;
  d.rest_to_rest.goal_rad << 1.4, 0.9;
  d.rest_to_rest.start_s = 0.5;
  d.rest_to_rest.duration_s = 2.0;
  return d;
}

TEST(RestToRest, DerivativesAgreeWithFiniteDifferencesInsideTheMove) {
  check_against_finite_differences<2>(move(), 0.55, 2.45);
}

TEST(RestToRest, AllDerivativesUpToFourVanishAtBothEndsAndPositionsHitTheEndpoints) {
  const auto d = move();
  for (double u : {0.0, 1.0}) {
    // The profile polynomial itself, evaluated exactly at the ends (not the clamped branch).
    for (int k = 1; k <= 4; ++k) EXPECT_EQ(R2::profile(u, k), 0.0) << k;
  }
  EXPECT_DOUBLE_EQ(R2::profile(1.0, 0), 1.0);
  // Just inside the ends, derivative k is O(u^(5-k)): tiny, and continuous with the rest.
  const double eps = 1e-4;
  for (int k = 1; k <= 4; ++k) {
    EXPECT_LT(std::fabs(R2::profile(eps, k)), 700 * std::pow(eps, 5 - k) * 120);
    EXPECT_LT(std::fabs(R2::profile(1 - eps, k)), 700 * std::pow(eps, 5 - k) * 120);
  }
  EXPECT_EQ(d.sample(0.0).q_rad, d.rest_to_rest.start_rad);
  EXPECT_LT((d.sample(10.0).q_rad - d.rest_to_rest.goal_rad).norm(), 1e-15);
  EXPECT_EQ(d.sample(10.0).dq_rad_s.norm(), 0.0);
  // Monotone profile: p' = 630 u^4 (1-u)^4 >= 0.
  EXPECT_NEAR(R2::profile(0.5, 1), 630.0 / 256.0, 1e-12);
}

// A start blend: the reference begins at the arm's angles, with the trajectory's own derivatives
// there (the blend's vanish at its ends), is C^4 throughout (finite differences) and is the
// trajectory itself, bit for bit, once the blend is over.
TEST(DesiredTrajectory, AStartBlendBeginsAtTheArmAndIsTheTrajectoryAfterIt) {
  const auto plain = paper_trajectory<double>();
  auto d = plain;
  const Vec<double, 2> arm(2.9, -0.4);  // far from q_ld(0) = (1.0, 1.2)
  d.blend_from(arm, 0.0, 2.0);
  const auto s0 = d.sample(0.0), p0 = plain.sample(0.0);
  EXPECT_LT((s0.q_rad - arm).cwiseAbs().maxCoeff(), 1e-15);
  for (int k = 1; k <= 4; ++k) EXPECT_LT((deriv(s0, k) - deriv(p0, k)).cwiseAbs().maxCoeff(), 1e-12);
  check_against_finite_differences<2>(d, 0.05, 1.95);
  for (double t : {2.0, 2.5, 7.0}) {
    const auto a = d.sample(t), b = plain.sample(t);
    for (int k = 0; k <= 4; ++k) EXPECT_EQ(deriv(a, k), deriv(b, k)) << t;
  }
  // A streamed reference is never blended (its host starts it).
  DesiredTrajectory<double, 2> streamed;
  streamed.kind = TrajectoryKind::kStreamed;
  streamed.blend_from(arm, 0.0, 2.0);
  EXPECT_FALSE(streamed.blending);
}

// A blend from the arm's state (a restart on an arm still moving): the reference begins at the
// arm's angles and velocities, is C^4 throughout, its velocity offset is gone after the given
// duration, and its angle offset moves no faster than the given rate: 8 rad at 3 rad/s takes
// 2.46 * 8 / 3 = 6.56 s instead of 1 s; after that it is the trajectory itself.
TEST(DesiredTrajectory, AStartBlendFromAMovingArmBeginsInItsStateAndKeepsTheOffsetRateBounded) {
  const auto plain = paper_trajectory<double>();
  auto d = plain;
  const Vec<double, 2> arm(9.0, 1.0), arm_velocity(-4.7, 10.0);  // q_ld(0) = (1.0, 1.2)
  const Vec<double, 2> rate = Vec<double, 2>::Constant(3.0);
  d.blend_from(arm, arm_velocity, 0.0, 1.0, rate);
  const auto s0 = d.sample(0.0);
  EXPECT_LT((s0.q_rad - arm).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((s0.dq_rad_s - arm_velocity).cwiseAbs().maxCoeff(), 1e-12);
  const double end_s = 2.4609375 * 8.0 / 3.0;
  check_against_finite_differences<2>(d, 0.05, end_s - 0.05);
  // Past the velocity term's 1 s only the angle offset's move is left: its rate stays within the
  // bound (joint 1 moves 8 rad; joint 2's 0.2 rad is well inside).
  double worst_rate = 0;
  for (double t = 1.0; t < end_s; t += 1e-3)
    worst_rate = std::max(worst_rate, std::fabs(d.sample(t).dq_rad_s(0) - plain.sample(t).dq_rad_s(0)));
  EXPECT_LE(worst_rate, 3.0 + 1e-9);
  EXPECT_GT(worst_rate, 2.9);  // the duration is just long enough, not longer
  EXPECT_GT(std::fabs(d.sample(end_s - 0.5).q_rad(0) - plain.sample(end_s - 0.5).q_rad(0)), 1e-3);
  for (double t : {end_s + 1e-6, end_s + 1.0}) {
    const auto a = d.sample(t), b = plain.sample(t);
    for (int k = 0; k <= 4; ++k) EXPECT_EQ(deriv(a, k), deriv(b, k)) << t;
  }
}

TEST(Trajectories, RejectInvalidParameters) {
  auto d = move();
  EXPECT_TRUE(d.validate().ok());
  d.rest_to_rest.duration_s = 0;
  EXPECT_EQ(d.validate().error, ConfigError::kNotPositive);
  auto p = paper_trajectory<double>();
  p.sinusoid.amplitude_rad(1) = INFINITY;
  EXPECT_EQ(p.validate().error, ConfigError::kNonFinite);
}

}  // namespace
}  // namespace fj
