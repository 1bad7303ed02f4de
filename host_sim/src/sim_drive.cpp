// SimDrive: the axis state machine, torque hold, watchdog and cyclic frames of sim_drive.hpp.
#include "fj/sim/sim_drive.hpp"

#include <cmath>

namespace fj::sim {

namespace odrive = protocol::odrive;

ConfigStatus SimDriveOptions::validate() const {
  const ConfigStatus c = conversion.validate();
  if (!c.ok()) return c;
  if (std::isnan(torque_limit_Nm)) return {ConfigError::kNonFinite, "drive.torque_limit_Nm"};
  if (!(torque_limit_Nm > 0.0)) return {ConfigError::kNotPositive, "drive.torque_limit_Nm"};
  if (heartbeat_period_us == 0) return {ConfigError::kNotPositive, "drive.heartbeat_period_us"};
  if (encoder_period_us == 0) return {ConfigError::kNotPositive, "drive.encoder_period_us"};
  return {};
}

SimDrive::SimDrive(hal::CanBus& can, std::uint8_t node_id, const SimDriveOptions& options,
                   std::uint64_t start_us)
    : can_(&can),
      node_id_(node_id),
      options_(options),
      now_us_(start_us),
      last_fed_us_(start_us),
      next_heartbeat_us_(start_us),
      next_estimate_us_(start_us) {
  config_ = options_.validate();
  if (config_.ok() && node_id > odrive::kMaxNodeId)
    config_ = {ConfigError::kOutOfRange, "drive.node_id"};
}

void SimDrive::observe_time(std::uint64_t now_us) {
  if (now_us > now_us_) now_us_ = now_us;
  if (booting_ && now_us_ >= boot_done_us_) booting_ = false;
}

void SimDrive::process_rx(std::uint64_t now_us) {
  observe_time(now_us);
  if (!config_.ok()) return;
  hal::CanFrame f;
  while (can_->receive(f) == hal::IoResult::kOk) {
    // A frame that arrived before the (re)boot finished was lost to the booting drive.
    if (f.timestamp_ticks < boot_done_us_) {
      ++counters_.frames_discarded_booting;
      continue;
    }
    handle(f);
  }
  check_watchdog(now_us_);
}

void SimDrive::handle(const hal::CanFrame& f) {
  if (f.is_extended() || f.is_error() || f.id > hal::kMaxStandardId) return;  // not CANSimple
  if (odrive::node_of(f.id) != node_id_) return;                              // not for us
  const std::uint64_t at_us = f.timestamp_ticks;
  check_watchdog(at_us);  // the watchdog may have expired before this frame arrived

  switch (static_cast<odrive::Cmd>(odrive::cmd_of(f.id))) {
    case odrive::Cmd::kSetInputTorque: {
      const auto d = odrive::decode_set_input_torque(f);
      if (!d.ok()) {
        rx_counters_.count_rejected(d.reason());
        return;
      }
      rx_counters_.count_accepted();
      last_fed_us_ = at_us;
      if (!armed()) {
        ++counters_.torque_commands_ignored;
        return;
      }
      const double wire_Nm = static_cast<double>(*d.get());
      const double limit = options_.torque_limit_Nm;
      applied_motor_Nm_ = wire_Nm > limit ? limit : (wire_Nm < -limit ? -limit : wire_Nm);
      if (applied_motor_Nm_ != wire_Nm) ++counters_.torque_commands_clipped;
      ++counters_.torque_commands_applied;
      return;
    }
    case odrive::Cmd::kSetAxisState: {
      const auto d = odrive::decode_set_axis_state(f);
      if (!d.ok()) {
        rx_counters_.count_rejected(d.reason());
        return;
      }
      rx_counters_.count_accepted();
      last_fed_us_ = at_us;
      request_state(*d.get(), at_us);
      return;
    }
    case odrive::Cmd::kEstop: {
      const auto d = odrive::decode_estop(f);
      if (!d.ok()) {
        rx_counters_.count_rejected(d.reason());
        return;
      }
      rx_counters_.count_accepted();
      last_fed_us_ = at_us;
      axis_error_ |= kAxisErrorEstopRequested;
      disarm();
      return;
    }
    case odrive::Cmd::kClearErrors: {
      const auto d = odrive::decode_clear_errors(f);
      if (!d.ok()) {
        rx_counters_.count_rejected(d.reason());
        return;
      }
      rx_counters_.count_accepted();
      last_fed_us_ = at_us;
      axis_error_ = 0;
      return;
    }
    case odrive::Cmd::kHeartbeat:            // messages this drive sends, never receives:
    case odrive::Cmd::kGetEncoderEstimates:  // another node uses our id, or an RTR request
      rx_counters_.count_rejected(f.is_rtr() ? protocol::RejectReason::kRtr
                                             : protocol::RejectReason::kUnknownId);
      return;
  }
  rx_counters_.count_rejected(protocol::RejectReason::kUnknownId);  // a command we do not implement
}

void SimDrive::request_state(odrive::AxisState requested, std::uint64_t at_us) {
  switch (requested) {
    case odrive::AxisState::kClosedLoopControl:
      if (axis_error_ != 0) {
        ++counters_.closed_loop_refused;
        return;
      }
      if (!armed()) {
        applied_motor_Nm_ = 0.0;
        last_fed_us_ = at_us;
      }
      axis_state_ = odrive::AxisState::kClosedLoopControl;
      return;
    case odrive::AxisState::kIdle:
    case odrive::AxisState::kUndefined:
      disarm();
      return;
  }
  axis_error_ |= kAxisErrorInvalidState;
  disarm();
}

void SimDrive::check_watchdog(std::uint64_t at_us) {
  if (!armed() || options_.watchdog_timeout_us == 0) return;
  if (at_us >= last_fed_us_ + options_.watchdog_timeout_us) {
    axis_error_ |= kAxisErrorWatchdogExpired;
    ++counters_.watchdog_expiries;
    disarm();
  }
}

void SimDrive::disarm() {
  axis_state_ = odrive::AxisState::kIdle;
  applied_motor_Nm_ = 0.0;
}

void SimDrive::send(const hal::CanFrame& f) {
  if (can_->send(f) != hal::IoResult::kOk) ++counters_.tx_refused;
}

void SimDrive::publish_due(std::uint64_t now_us, double motor_angle_rad,
                           double motor_velocity_rad_s) {
  observe_time(now_us);
  if (booting_ || !config_.ok()) return;
  if (now_us_ >= next_heartbeat_us_) {
    odrive::Heartbeat hb;
    hb.axis_error = axis_error_;
    hb.axis_state = axis_state_;
    send(odrive::encode_heartbeat(node_id_, hb));
    ++counters_.heartbeats_sent;
    while (next_heartbeat_us_ <= now_us_) next_heartbeat_us_ += options_.heartbeat_period_us;
  }
  if (now_us_ >= next_estimate_us_) {
    const odrive::EncoderEstimates e{
        options_.conversion.motor_position_rev(motor_angle_rad),
        options_.conversion.motor_velocity_rev_s(motor_velocity_rad_s)};
    if (const auto frame = odrive::encode_encoder_estimates(node_id_, e)) {
      send(*frame);
      ++counters_.estimates_sent;
    } else {
      ++counters_.estimates_not_finite;
    }
    while (next_estimate_us_ <= now_us_) next_estimate_us_ += options_.encoder_period_us;
  }
}

void SimDrive::reboot() {
  axis_state_ = odrive::AxisState::kIdle;
  axis_error_ = 0;
  applied_motor_Nm_ = 0.0;
  booting_ = options_.boot_time_us > 0;
  boot_done_us_ = now_us_ + options_.boot_time_us;
  next_heartbeat_us_ = boot_done_us_;
  next_estimate_us_ = boot_done_us_;
}

void SimDrive::inject_error(std::uint32_t axis_error_bits) {
  axis_error_ |= axis_error_bits;
  if (axis_error_ != 0) disarm();
}

}  // namespace fj::sim
