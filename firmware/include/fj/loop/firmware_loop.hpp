#pragma once
// The fixed-rate firmware loop. One tick() per period, in this order:
//   (a) drain received frames (at most kMaxFramesPerTick): the link encoders' through their
//       validating decoder, a streamed reference's waypoints into its assembler, every other
//       through the DriveBus, into per-joint samples that carry their age;
//   (b) estimate velocities where configured (VelocityEstimator, predict every tick, correct on
//       each new position);
//   (c) supervise (Supervisor), and in Run step the controller at the run time: whole ticks
//       since the run's start and the period in nanoseconds (RunTime), exact at any run length;
//       at every run start first check that the reference starts near the arm
//       (LoopOptions::max_start_offset_rad, else Fault::kReferenceFarFromArm);
//   (d) saturate torque per joint and limit its slew (TorqueLimiter);
//   (e) send what the supervisor decided (the torque, or zero torque, disable, enable, fault
//       reset) in the frames of the drives' protocol (DriveBus::transmit).
// The clock is checked, not trusted: a `now` that does not advance past the previous tick's is
// Fault::kClockNotAdvancing (torque off, drives disabled; every time limit counts on the clock),
// and a jump of more than max_missed_ticks periods is an overrun (counted; in Run, fault 201).
// Statically sized; no heap; no exceptions; bounded time (the drain bound and fixed N). The
// objects it uses (controller, drives, bus) are owned by the composition root and passed by
// reference. The loop knows no drive protocol: `Drives` is any hal::DriveBus (ODrive CANSimple,
// CANopen CiA 402, in hal/backends/), chosen by the composition root.
// Can: hal::CanBus (virtual dispatch, any backend) or a concrete `final` backend, which the
// compiler then calls directly: a tick without indirect calls, so its call tree can be checked
// from the disassembly (tests/pil: stack, soft double).
// A streamed reference runs on its sender's clock: the loop samples it in SafeStop too (its
// ring keeps sliding with the host's waypoints, its starvation stays measured), and a resume
// continues that clock instead of restarting it at t = 0 (which would replay a ring long since
// overwritten). After a recovery from Fault the stream is forgotten: the next complete waypoint
// is time 0 of a new run, as at the first start.
// Interaction: an InteractionMonitor (fj/interaction/interaction_monitor.hpp) given with
// take_interaction() sees every sample the law gets, in Run, and may replace the law's torque by
// a collision reaction (before the limiter); it restarts at every run start, and
// request_resume() during a reaction ends it at the next tick as a run resume does (the law
// restarts, the reference is checked against the arm). The default NoInteraction adds no code.
#include <cstdint>
#include <optional>
#include <type_traits>

#include "fj/control/tracking_controller.hpp"
#include "fj/hal/can_bus.hpp"
#include "fj/hal/drive.hpp"
#include "fj/hal/fault.hpp"
#include "fj/interaction/interaction_monitor.hpp"
#include "fj/math/as_real.hpp"
#include "fj/loop/joint_feedback.hpp"
#include "fj/loop/loop_options.hpp"
#include "fj/loop/loop_stats.hpp"
#include "fj/loop/supervisor.hpp"
#include "fj/loop/torque_limiter.hpp"
#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/protocol/reject_counters.hpp"
#include "fj/protocol/waypoint_frame.hpp"
#include "fj/trajectory/run_time.hpp"
#include "fj/trajectory/trajectory_sample.hpp"
#include "fj/trajectory/waypoint_assembler.hpp"

namespace fj {

template <TrackingController Controller, hal::DriveBus Drives, class Can = hal::CanBus,
          class Interaction = NoInteraction>
class FirmwareLoop {
  static_assert(std::is_base_of_v<hal::CanBus, Can>, "Can must implement fj::hal::CanBus");
  static_assert(Drives::kDrives == static_cast<std::size_t>(Controller::N),
                "one drive per joint");

 public:
  using T = typename Controller::T;
  static constexpr int kN = Controller::N;
  static constexpr std::size_t N = static_cast<std::size_t>(kN);
  using Options = LoopOptions<T, N>;
  // Two frames per joint per tick plus heartbeats fit with a wide margin (docs/can/protocol.md).
  static constexpr int kMaxFramesPerTick = 16 * kN + 16;

  FirmwareLoop(const Options& options, Controller& controller, Drives& drives, Can& bus)
      : opt_(options), controller_(controller), drives_(drives), bus_(bus), feedback_(options),
        period_ns_(whole_period_ns(options.period_s)),
        stale_after_ticks_(options.stale_after_ticks()),
        heartbeat_timeout_ticks_(options.heartbeat_timeout_ticks()),
        supervisor_(SupervisorTimeouts{heartbeat_timeout_ticks_, options.enable_timeout_ticks,
                                       options.enable_retry_ticks, options.max_missed_ticks, 100,
                                       options.auto_enable}) {
    config_ = options.validate();
    if (config_.ok()) config_ = drives.config_status();
    if (config_.ok()) config_ = check_link_ids_free(options, drives);
    if (config_.ok()) config_ = controller.config_status();
    if (config_.ok()) config_ = derive_deflection_limit(controller.nominal_stiffness_Nm_per_rad());
    limiter_.configure(options.torque_limit_Nm, options.effective_torque_slew_Nm_per_s(), options.period_s);
  }

  ConfigStatus config_status() const { return config_; }

  /// Context: the composition root, before the first tick. The loop decodes the waypoint frames
  /// of opt.bus.waypoint_node_id (one per joint) into `waypoints`, whose reference the
  /// controller tracks (DesiredTrajectory kind kStreamed). Without it those ids are unknown.
  /// Their ids must be free of the drives' protocol, else the configuration is invalid.
  void take_waypoints(WaypointAssembler<T, kN>& waypoints) {
    waypoints_ = &waypoints;
    if (!config_.ok()) return;
    for (int j = 0; j < kN; ++j)
      if (drives_.uses_id(protocol::waypoint::can_id(opt_.bus.waypoint_node_id, static_cast<std::uint8_t>(j))))
        config_ = {ConfigError::kOutOfRange, "bus.waypoint_node_id (an id of the drives' protocol)"};
  }
  const WaypointAssembler<T, kN>* waypoints() const { return waypoints_; }

  /// Context: the composition root, before the first tick. The monitor whose reaction may
  /// replace the law's torque (an invalid one is an invalid configuration).
  void take_interaction(Interaction& monitor)
    requires Interaction::kEnabled
  {
    interaction_ = &monitor;
    if (config_.ok() && !monitor.valid()) config_ = {ConfigError::kOutOfRange, "interaction"};
  }
  const Interaction* interaction() const { return interaction_; }

  /// Context: loop. Exactly once per period; `now` counts periods (a skipped period shows as a
  /// jump and is counted as missed). `now` must advance at every tick, else the loop faults.
  void tick(Tick now) {
    const bool clock_stalled = has_ticked_ && now <= last_tick_;
    const Tick jump = has_ticked_ && !clock_stalled ? now - last_tick_ - 1 : 0;
    const std::uint32_t missed = jump > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(jump);
    has_ticked_ = true;
    last_tick_ = now;
    count(stats_.ticks);
    count_up(stats_.missed_ticks, missed);
    if (missed > opt_.max_missed_ticks) count(stats_.overruns);
    if (clock_stalled) count(stats_.clock_not_advancing);

    feedback_.predict();
    drain(now);

    SupervisorInputs in;
    in.now = now;
    in.options_valid = config_.ok();
    in.missed_ticks = missed;
    in.clock_stalled = clock_stalled;
    in.bus_off = bus_.bus_state() == hal::BusState::kBusOff;
    in.feedback_fresh = feedback_.oldest_feedback_age(now) <= stale_after_ticks_;
    in.reference_starved = controller_.trajectory().starved();
    in.all_heartbeats_fresh = true;
    in.all_drives_enabled = true;
    for (std::size_t j = 0; j < N; ++j) {
      const Sample<hal::DriveStatus>& st = drives_.status(j);
      if (!st.fresh(now, heartbeat_timeout_ticks_)) {
        in.all_heartbeats_fresh = false;
        in.all_drives_enabled = false;
        continue;
      }
      if (st.value.reports_error()) in.any_drive_error = true;
      if (!st.value.enabled()) in.all_drives_enabled = false;
    }

    const SupervisorActions a = supervisor_.update(in);
    // In Fault the drives are disabled: the torque in force is zero.
    if (supervisor_.state() == LoopState::kFault) last_tau_Nm_.setZero();
    if (a.recover_bus && bus_.bus_state() == hal::BusState::kBusOff) (void)bus_.request_bus_off_recovery();
    // Recovery: forget what the drives said before the fault reset (their status carries the old
    // error until they send a new one) and resynchronise the link sequence counters.
    if (a.send_clear_errors) {
      feedback_.clear();
      drives_.forget_status();
    }
    if (a.recover_bus && waypoints_ != nullptr) waypoints_->reset();
    command_ = {};
    command_.clear_faults = a.send_clear_errors;
    command_.disable = a.send_estop;
    command_.enable = a.send_enable;
    const bool streamed = controller_.trajectory().streamed();
    // A resume asked for during a collision reaction ends it: a run resume.
    bool resume_reaction = false;
    if constexpr (Interaction::kEnabled) {
      if (interaction_ != nullptr) {
        if (a.start_run || a.resume_run) interaction_->restart();
        if (reaction_resume_requested_ && a.send_torque && interaction_->reacting()) {
          interaction_->clear_reaction();
          resume_reaction = true;
        }
      }
    }
    reaction_resume_requested_ = false;
    if (a.start_run || a.resume_run || resume_reaction) {
      controller_.restart();
      limiter_.reset();
      if (a.start_run || !streamed) run_start_ = now;
      if (opt_.start_blend_s > T(0) && !streamed) {
        Vec<T, kN> q_l, dq_l;
        for (std::size_t j = 0; j < N; ++j) {
          q_l(static_cast<int>(j)) = feedback_.link(j).value.position_rad;
          dq_l(static_cast<int>(j)) = feedback_.link(j).value.velocity_rad_s;
        }
        // From the arm's state (angles and velocities): a restart on an arm still moving after a
        // stop begins at zero tracking error. The offset goes no faster than a tenth of the
        // velocity plausibility bound (its default is ten times the fastest joint of the arms
        // this is for, loop_options.hpp): pulled back a whole turn in start_blend_s = 1 s, an arm
        // that fell at zero torque passed that bound, its samples were rejected and the loop
        // stopped again and again.
        controller_.blend_start(q_l, dq_l, run_time(now), opt_.start_blend_s,
                                Vec<T, kN>(opt_.max_velocity_rad_s / T(10)));
      }
    }
    if ((a.start_run || a.resume_run || resume_reaction) && !reference_near_arm(now)) {
      supervisor_.raise(Fault::kReferenceFarFromArm, now);
      stop_torque();
    } else if (a.send_torque) {
      run_controller(now);
    } else if (streamed && supervisor_.state() == LoopState::kSafeStop) {
      (void)controller_.trajectory().sample(run_time(now));  // keep the stream's clock
    }
    if (a.send_zero_torque) {
      limiter_.reset();
      last_tau_Nm_.setZero();
      send_torques(last_tau_Nm_);
    }
    // An invalid configuration sends nothing at all (a CiA 402 bus would otherwise get SYNC and
    // RPDOs every tick, addressed by ids nobody validated).
    if (config_.ok()) transmit(now);
  }

  /// Context: any. Operator requests, acted on at the next tick.
  void request_enable() { supervisor_.request_enable(); }
  void request_resume() {
    supervisor_.request_resume();
    reaction_resume_requested_ = true;
  }
  void request_recovery() { supervisor_.request_recovery(); }

  LoopState state() const { return supervisor_.state(); }
  Fault latched_fault() const { return supervisor_.latched_fault(); }
  const Supervisor& supervisor() const { return supervisor_; }
  const LoopStats& stats() const { return stats_; }
  const protocol::RejectCounters& reject_counters() const { return counters_; }
  const Drives& drives() const { return drives_; }
  const JointFeedback<T, N>& feedback() const { return feedback_; }
  const JointMeasurement<T, kN>& last_measurement() const { return last_y_; }
  const Vec<T, kN>& last_torque_Nm() const { return last_tau_Nm_; }
  // The run's time at tick `now`: exact (whole ticks since the run's start, period in ns).
  RunTime<T> run_time(Tick now) const {
    return RunTime<T>::of_ticks(ticks_since(now, run_start_), period_ns_);
  }
  // The same in seconds, for telemetry (a float loses resolution as it grows; the controller
  // gets run_time()).
  T run_time_s(Tick now) const { return run_time(now).seconds(); }
  // The deflection limit in force: LoopOptions::max_deflection_rad, or derived (see there).
  const Vec<T, kN>& max_deflection_rad() const { return max_deflection_rad_; }
  Tick run_start_tick() const { return run_start_; }
  const Controller& controller() const { return controller_; }

 private:
  void drain(Tick now) {
    hal::CanFrame f;
    int n = 0;
    for (; n < kMaxFramesPerTick; ++n) {
      if (bus_.receive(f) != hal::IoResult::kOk) break;
      count(stats_.frames_received);
      const std::optional<protocol::RejectReason> why = ingest(f, now);
      if (why) {
        count(stats_.frames_rejected);
        counters_.count_rejected(*why);
        continue;
      }
      count(stats_.frames_accepted);
      counters_.count_accepted();
    }
    if (n == kMaxFramesPerTick) count(stats_.rx_drain_limit_hits);
  }

  // One received frame; empty when accepted, else why not. Check order (first failure wins):
  // error frame, extended id, RTR, then the id: a link encoder's, else a waypoint's (when the
  // loop takes a stream), else the drives' (which validate their own), else unknown.
  std::optional<protocol::RejectReason> ingest(const hal::CanFrame& f, Tick now) {
    using protocol::RejectReason;
    if (f.is_error()) return RejectReason::kErrorFrame;
    if (f.is_extended()) return RejectReason::kExtendedId;
    if (f.is_rtr()) return RejectReason::kRtr;
    if (f.id > hal::kMaxStandardId) return RejectReason::kUnknownId;
    for (std::size_t j = 0; j < N; ++j) {
      const auto& cfg = opt_.bus.link_encoders[j];
      if (f.id != protocol::link::state_can_id(cfg.node_id)) continue;
      const auto d = protocol::link::decode_link_encoder_state(f, cfg);
      if (d.get() == nullptr) return d.reason();
      if (opt_.link_velocity == VelocitySource::kReported &&
          !plausible(cfg.template velocity_rad_s<T>(d.get()->velocity_raw),
                     opt_.max_velocity_rad_s(static_cast<int>(j))))
        return RejectReason::kImplausible;
      count_up(stats_.link_frames_lost, feedback_.ingest_link(j, *d.get(), now));
      return std::nullopt;
    }
    if (waypoints_ != nullptr && protocol::waypoint::joint_of(f.id, opt_.bus.waypoint_node_id, kN) >= 0) {
      const auto d = protocol::waypoint::decode(f, opt_.bus.waypoint_node_id, kN);
      if (d.get() == nullptr) return d.reason();
      waypoints_->take(*d.get());
      return std::nullopt;
    }
    const hal::DriveRx rx = drives_.receive(f, now);
    switch (rx.kind) {
      case hal::DriveRxKind::kNotMine: return RejectReason::kUnknownId;
      case hal::DriveRxKind::kRejected: return rx.reason;
      case hal::DriveRxKind::kFeedback: {
        const hal::DriveFeedback& fb = drives_.feedback(rx.joint).value;
        if (opt_.motor_velocity == VelocitySource::kReported &&
            !plausible(opt_.drives[rx.joint].joint_velocity_rad_s(fb.velocity_rev_s),
                       opt_.max_velocity_rad_s(static_cast<int>(rx.joint))))
          return RejectReason::kImplausible;
        feedback_.ingest_motor(rx.joint, fb, now);
        return std::nullopt;
      }
      case hal::DriveRxKind::kStatus:
      case hal::DriveRxKind::kOther: return std::nullopt;
    }
    return RejectReason::kUnknownId;
  }

  static bool plausible(T velocity_rad_s, T bound_rad_s) {
    return velocity_rad_s <= bound_rad_s && -velocity_rad_s <= bound_rad_s;  // NaN fails
  }

  // LoopOptions::max_deflection_rad, its zeros derived from the torque limit and the law's
  // stiffness (kDeflectionLimitTorqueMultiple * torque_limit_Nm / K); refused when K is not
  // positive and finite for a joint to be derived.
  ConfigStatus derive_deflection_limit(const Vec<T, kN>& stiffness_Nm_per_rad) {
    for (int i = 0; i < kN; ++i) {
      const T given = opt_.max_deflection_rad(i);
      if (given > T(0)) {
        max_deflection_rad_(i) = given;
        continue;
      }
      const T k = stiffness_Nm_per_rad(i);
      if (!(k > T(0)) || !std::isfinite(k))
        return {ConfigError::kNotPositive, "loop.max_deflection_rad (derived: the law's stiffness)"};
      max_deflection_rad_(i) = T(kDeflectionLimitTorqueMultiple) * opt_.torque_limit_Nm(i) / k;
    }
    return {};
  }

  // Every link encoder id must be free of the drives' protocol (a CANopen heartbeat 0x700 + n
  // can equal a link encoder's id; CANSimple's node ranges cannot).
  static ConfigStatus check_link_ids_free(const Options& options, const Drives& drives) {
    for (const auto& cfg : options.bus.link_encoders)
      if (drives.uses_id(protocol::link::state_can_id(cfg.node_id)))
        return {ConfigError::kOutOfRange, "bus.link_encoders.node_id (an id of the drives' protocol)"};
    return {};
  }

  // A sample that did not arrive this tick (late or lost; fresh enough, or the supervisor would
  // not be in Run) is extrapolated over its age at its own velocity, and counted.
  T bridged_position(const Sample<JointSample<T>>& s, Tick now) {
    const Tick age = s.age(now);
    if (age == 0) return s.value.position_rad;
    count(stats_.bridged_samples);
    if (age > stats_.max_bridged_age_ticks) stats_.max_bridged_age_ticks = static_cast<std::uint32_t>(age);
    return s.value.position_rad + as_real<T>(age) * opt_.period_s * s.value.velocity_rad_s;
  }

  void run_controller(Tick now) {
    JointMeasurement<T, kN> y;
    for (std::size_t j = 0; j < N; ++j) {
      const int i = static_cast<int>(j);
      y.ql_rad(i) = bridged_position(feedback_.link(j), now);
      y.dql_rad_s(i) = feedback_.link(j).value.velocity_rad_s;
      y.qm_rad(i) = bridged_position(feedback_.motor(j), now);
      y.dqm_rad_s(i) = feedback_.motor(j).value.velocity_rad_s;
    }
    last_y_ = y;
    count(stats_.run_ticks);
    if (!y.finite()) {
      supervisor_.raise(Fault::kNonFiniteState, now);
      return stop_torque();
    }
    // Plausibility of what the sensors said (the last samples as received, not extrapolated: a
    // bridged gap must not look like an encoder jump).
    Vec<T, kN> deflection_rad;
    for (std::size_t j = 0; j < N; ++j)
      deflection_rad(static_cast<int>(j)) =
          feedback_.motor(j).value.position_rad - feedback_.link(j).value.position_rad;
    if ((deflection_rad.cwiseAbs().array() > max_deflection_rad_.array()).any()) {
      supervisor_.raise(Fault::kDeflectionOutOfRange, now);
      return stop_torque();
    }
    const TorqueCommand<T, kN> cmd = controller_.step(y, run_time(now));
    if (cmd.fault != StepFault::kNone) {
      supervisor_.raise(cmd.fault == StepFault::kInvalidConfig ? Fault::kInvalidConfig
                        : cmd.fault == StepFault::kNonFiniteMeasurement ? Fault::kNonFiniteState
                                                                        : Fault::kNonFiniteCommand,
                        now);
      return stop_torque();
    }
    Vec<T, kN> tau_Nm = cmd.tau_Nm;
    if constexpr (Interaction::kEnabled)
      if (interaction_ != nullptr) tau_Nm = interaction_->react(y, cmd.tau_Nm, now);
    const auto limited = limiter_.apply(tau_Nm);
    if (limited.saturated) count(stats_.torque_saturated_ticks);
    if (limited.slew_limited) count(stats_.torque_slew_limited_ticks);
    last_tau_Nm_ = limited.tau_Nm;
    send_torques(last_tau_Nm_);
  }

  // The reference at this tick's run time against the last link angles received (not
  // extrapolated), joint by joint. Counted when refused.
  bool reference_near_arm(Tick now) {
    const TrajectorySample<T, kN> r = controller_.trajectory().sample(run_time(now));
    for (std::size_t j = 0; j < N; ++j) {
      const int i = static_cast<int>(j);
      const T offset = r.q_rad(i) - feedback_.link(j).value.position_rad;
      if (!(offset <= opt_.max_start_offset_rad(i) && -offset <= opt_.max_start_offset_rad(i))) {
        count(stats_.starts_refused);
        return false;
      }
    }
    return true;
  }

  // After a fault found while running: nothing but zero torque leaves this tick (Estop follows
  // on the next tick from the Fault state).
  void stop_torque() {
    last_tau_Nm_.setZero();
    limiter_.reset();
    send_torques(last_tau_Nm_);
  }

  // This tick's torque, motor side, for transmit().
  void send_torques(const Vec<T, kN>& tau_Nm) {
    command_.send_torque = true;
    for (std::size_t j = 0; j < N; ++j)
      command_.motor_torque_Nm[j] = opt_.drives[j].motor_torque_Nm(tau_Nm(static_cast<int>(j)));
  }

  void transmit(Tick now) {
    batch_.clear();
    // A torque that cannot be encoded (not finite) cannot happen after the finite checks;
    // counted if it does.
    count_up(stats_.send_error, drives_.transmit(command_, now, batch_));
    count_up(stats_.send_error, batch_.overflowed);
    for (std::size_t i = 0; i < batch_.count; ++i) send(batch_.frames[i]);
  }

  void send(const hal::CanFrame& f) {
    switch (bus_.send(f)) {
      case hal::IoResult::kOk: count(stats_.frames_sent); break;
      case hal::IoResult::kBusy: count(stats_.send_busy); break;
      default: count(stats_.send_error); break;
    }
  }

  Options opt_;
  Controller& controller_;
  Drives& drives_;
  Can& bus_;
  WaypointAssembler<T, kN>* waypoints_ = nullptr;
  Interaction* interaction_ = nullptr;
  bool reaction_resume_requested_ = false;
  JointFeedback<T, N> feedback_;
  protocol::RejectCounters counters_{};
  hal::DriveCommand<N> command_{};
  hal::FrameBatch<Drives::kMaxFramesPerTick> batch_{};
  std::uint32_t period_ns_;
  Vec<T, kN> max_deflection_rad_ = Vec<T, kN>::Zero();
  std::uint32_t stale_after_ticks_;
  std::uint32_t heartbeat_timeout_ticks_;
  Supervisor supervisor_;
  TorqueLimiter<T, kN> limiter_{};
  ConfigStatus config_{};
  LoopStats stats_{};
  JointMeasurement<T, kN> last_y_{};
  Vec<T, kN> last_tau_Nm_ = Vec<T, kN>::Zero();
  Tick last_tick_ = 0;
  Tick run_start_ = 0;
  bool has_ticked_ = false;
};

}  // namespace fj
