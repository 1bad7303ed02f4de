#pragma once
// Everything the firmware loop is built from, in one options struct with documented units and
// defaults, validated once by the composition root (FirmwareLoop's constructor).
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "fj/config_status.hpp"
#include "fj/math/checks.hpp"
#include "fj/math/types.hpp"
#include "fj/protocol/bus_layout.hpp"
#include "fj/protocol/drive_conversion.hpp"
#include "fj/trajectory/run_time.hpp"

namespace fj {

enum class VelocitySource : std::uint8_t {
  kReported = 0,   // use the velocity the sensor sends (drive estimate, link encoder field)
  kEstimated = 1,  // estimate from positions (VelocityEstimator)
};

// LoopOptions::max_start_offset_rad's default (below), for tools that configure it.
inline constexpr double kDefaultMaxStartOffset_rad = 0.5;
// LoopOptions::torque_slew_Nm_per_s's default (0: derived) in shares of the torque limit per
// tick: 0.4, 20 N m per 1 ms tick at the default 50 N m (full scale in 3 ticks, a reversal in
// 5). Per tick, because a rate limiter's lag is what destabilises a law, and that is counted in
// ticks: at 0.2 (1e4 N m/s at 1 kHz), 6 of the 12 passivity_based trials of the 5 %-loss
// sweep (coarse encoders, latency; tests/comparison/lossy_bus_test.cpp) went unstable and
// stopped, at 0.4 none of the 84. Franka's arms limit the torque rate to 1000 N m/s (with
// inner loops of their own).
inline constexpr double kDefaultTorqueSlewShareOfLimitPerTick = 0.4;
// LoopOptions::max_velocity_rad_s's default, joint side: 30 rad/s (1.7e3 deg/s), ten times the
// fastest joint of the arms this is for (LBR iiwa 85-135 deg/s, Panda 150-180 deg/s); at a
// 100:1 gear 29,000 rpm at the motor.
inline constexpr double kDefaultMaxVelocity_rad_s = 30.0;
// The derived deflection limit in multiples of torque_limit_Nm / K: twice the static
// deflection under the torque limit (an undamped spring under a torque step swings to twice its
// static deflection) plus once more for the gravity the limit holds.
inline constexpr double kDeflectionLimitTorqueMultiple = 3.0;

template <class T, std::size_t N>
struct LoopOptions {
  static constexpr int kN = static_cast<int>(N);

  T period_s = T(0.001);
  protocol::BusLayout<N> bus{};
  std::array<protocol::DriveConversion<T>, N> drives{};

  // Limits in time, counted in ticks of period_s (rounded up; at least one tick), so that a loop
  // at another rate keeps the same protection. No wall clock is read.
  //
  // Feedback older than this is stale: SafeStop (fault 200). Until then a joint whose frame is
  // late or lost is bridged: the controller sees its last sample extrapolated at its velocity
  // (position + age * velocity), and every bridged sample is counted (LoopStats). Default 10 ms:
  // at 5 % independent frame loss, ten losses in a row of one stream have probability 1e-13 per
  // tick, and 10 ms of constant-velocity extrapolation errs by a^2 t^2 / 2 = 0.5 mrad at
  // 10 rad/s^2.
  T stale_after_s = T(0.01);
  // No heartbeat from a drive for this long: fault 300. Drives send one every 100 ms; 0.75 s
  // needs seven losses in a row (8e-10 per heartbeat at 5 % loss). A dead drive is caught sooner
  // by the staleness limit: its encoder estimates stop too.
  T heartbeat_timeout_s = T(0.75);
  // Enable must complete (every drive reports closed loop) within this: fault 305.
  std::uint32_t enable_timeout_ticks = 1000;
  // Set_Axis_State is repeated this often while enabling (a lost request is retried).
  std::uint32_t enable_retry_ticks = 50;
  // More than this many consecutive periods missed between two ticks: SafeStop (fault 201).
  std::uint32_t max_missed_ticks = 2;
  // Enter Enable automatically when the drives are up (false: wait for request_enable()).
  bool auto_enable = true;

  Vec<T, kN> torque_limit_Nm = Vec<T, kN>::Constant(T(50));
  // Per tick the torque moves at most torque_slew_Nm_per_s * period_s. 0 (the default):
  // derived, kDefaultTorqueSlewShareOfLimitPerTick * torque_limit_Nm per tick (2e4 N m/s at
  // 50 N m and 1 kHz). A slew of the whole torque limit per tick or more limits nothing and
  // is refused.
  Vec<T, kN> torque_slew_Nm_per_s = Vec<T, kN>::Zero();
  // Plausibility of each joint's feedback: |q_m - q_l| (joint side) above this is
  // Fault::kDeflectionOutOfRange (SafeStop) instead of a controller step. A sound value is a
  // margin above what the spring can deflect. 0 (the default): derived by the loop from the
  // torque limit and the law's stiffness K (TrackingController::nominal_stiffness_Nm_per_rad),
  // kDeflectionLimitTorqueMultiple * torque_limit_Nm / K: 1.5 rad on the paper's joint 1
  // (50 N m, 100 N m/rad), 0.19 rad on the iiwa's first (320 N m, 5000 N m/rad). A jump of a link or motor
  // encoder larger than that, or a single-turn link encoder unwrapped wrongly (2 pi), never
  // reaches the controller as a tracking error. > 0: that limit; infinity turns it off.
  Vec<T, kN> max_deflection_rad = Vec<T, kN>::Zero();
  // Plausibility of each reported velocity, joint side: a motor or link velocity beyond this in
  // a frame whose velocity the loop uses (VelocitySource::kReported) rejects the frame
  // (RejectReason::kImplausible, counted like a malformed frame). > 0, finite.
  Vec<T, kN> max_velocity_rad_s = Vec<T, kN>::Constant(T(kDefaultMaxVelocity_rad_s));
  // At every run start (the first, a resume from SafeStop, the one after a recovery) the
  // reference's position must lie within this of each measured link angle, else
  // Fault::kReferenceFarFromArm (SafeStop, zero torque) instead of a controller step: a law
  // started far from its reference asks for the torque limit at once. > 0; infinity turns it
  // off. Default 0.5 rad: five times the 0.1 rad start offset of the paper's cases (the largest
  // any shipped scenario starts with); after a safe stop at zero torque an arm that sagged, or a
  // host that streamed on, is caught.
  Vec<T, kN> max_start_offset_rad = Vec<T, kN>::Constant(T(kDefaultMaxStartOffset_rad));
  // > 0: every run start of a compiled-in trajectory begins at the measured link angles and
  // blends into the trajectory over this time (a C4 rest-to-rest move of the offset to zero;
  // DesiredTrajectory::blend_from), instead of starting the law at the error. For a restart
  // after a stop, where the arm sagged. 0 (the default): off, the run starts on the trajectory,
  // as the paper's cases do. A streamed reference is never blended: its host starts it.
  T start_blend_s = T(0);

  VelocitySource motor_velocity = VelocitySource::kReported;
  VelocitySource link_velocity = VelocitySource::kReported;
  T estimator_bandwidth_rad_s = T(250);

  // The slew limit in force: the given one, or the derived one where 0.
  Vec<T, kN> effective_torque_slew_Nm_per_s() const {
    Vec<T, kN> v = torque_slew_Nm_per_s;
    for (int i = 0; i < kN; ++i)
      if (v(i) == T(0)) v(i) = T(kDefaultTorqueSlewShareOfLimitPerTick) * torque_limit_Nm(i) / period_s;
    return v;
  }

  // The limits above in ticks: ceil(limit / period), at least 1. A relative slack of 1e-5 (far
  // above float's rounding of the division, far below a tick) keeps a limit that is a whole
  // number of periods (0.75 s at 1 ms) from rounding up to one tick more.
  std::uint32_t ticks_for(T limit_s) const {
    const T ticks = limit_s / period_s;
    if (!(ticks < T(4e9))) return 4000000000u;  // also NaN; validate() refuses both
    const auto whole = static_cast<std::uint32_t>(ticks);
    const std::uint32_t n = T(whole) + ticks * T(1e-5) >= ticks ? whole : whole + 1;
    return n == 0 ? 1 : n;
  }
  std::uint32_t stale_after_ticks() const { return ticks_for(stale_after_s); }
  std::uint32_t heartbeat_timeout_ticks() const { return ticks_for(heartbeat_timeout_s); }

  ConfigStatus validate() const {
    const ConfigStatus base = first_error(
        {check_finite_positive(period_s, "loop.period_s"), bus.validate(),
         check_finite_positive(stale_after_s, "loop.stale_after_s"),
         check_finite_positive(heartbeat_timeout_s, "loop.heartbeat_timeout_s"),
         check_all_positive(torque_limit_Nm, "loop.torque_limit_Nm"),
         check_all_positive(max_velocity_rad_s, "loop.max_velocity_rad_s"),
         check_finite_positive(estimator_bandwidth_rad_s, "loop.estimator_bandwidth_rad_s")});
    if (!base.ok()) return base;
    for (const auto& d : drives) {
      const ConfigStatus s = d.validate();
      if (!s.ok()) return s;
    }
    if (whole_period_ns(period_s) == 0)
      return {ConfigError::kOutOfRange, "loop.period_s (above 4.29 s)"};
    if (!(max_deflection_rad.array() >= T(0)).all())  // NaN fails too; 0: derived
      return {ConfigError::kNotPositive, "loop.max_deflection_rad"};
    if (!(torque_slew_Nm_per_s.array() >= T(0)).all() || !all_finite(torque_slew_Nm_per_s))
      return {ConfigError::kNotPositive, "loop.torque_slew_Nm_per_s"};
    if (((torque_slew_Nm_per_s * period_s).array() >= torque_limit_Nm.array()).any())
      return {ConfigError::kOutOfRange,
              "loop.torque_slew_Nm_per_s (a step of the whole torque limit per tick: limits nothing)"};
    if (!(max_start_offset_rad.array() > T(0)).all())
      return {ConfigError::kNotPositive, "loop.max_start_offset_rad"};
    if (!(start_blend_s >= T(0)) || !std::isfinite(start_blend_s))
      return {ConfigError::kOutOfRange, "loop.start_blend_s"};
    if (estimator_bandwidth_rad_s * period_s > T(0.5))
      return {ConfigError::kOutOfRange, "loop.estimator_bandwidth_rad_s (w T > 0.5)"};
    if (stale_after_s / period_s >= T(4e9)) return {ConfigError::kOutOfRange, "loop.stale_after_s"};
    if (heartbeat_timeout_s / period_s >= T(4e9))
      return {ConfigError::kOutOfRange, "loop.heartbeat_timeout_s"};
    if (enable_timeout_ticks == 0 || enable_retry_ticks == 0)
      return {ConfigError::kOutOfRange, "loop.enable_timeout_ticks"};
    if (enable_retry_ticks > enable_timeout_ticks)
      return {ConfigError::kOutOfRange, "loop.enable_retry_ticks (above enable_timeout_ticks: never retried)"};
    return {};
  }
};

}  // namespace fj
