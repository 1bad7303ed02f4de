// SimCia402Drive: NMT, the SYNC-paced CiA 402 state machine, torque hold, the RPDO timeout and
// the cyclic frames of sim_cia402_drive.hpp.
#include "fj/sim/sim_cia402_drive.hpp"

#include <cmath>
#include <numbers>

namespace fj::sim {

namespace c4 = protocol::cia402;
using c4::Command;
using c4::NmtState;
using c4::State;

namespace {

constexpr std::uint16_t kStatuswordVoltageEnabled = 0x0010;  // bit 4
constexpr std::uint16_t kStatuswordRemote = 0x0200;          // bit 9

// Error register 0x1001: generic (bit 0) plus the class of the code's first digit (CiA 301:
// 0x2xxx current bit 1, 0x3xxx voltage bit 2, 0x4xxx temperature bit 3, 0x8xxx communication
// bit 4); 0 for the error reset code.
constexpr std::uint8_t error_register_of(std::uint16_t code) {
  constexpr std::uint8_t kClassBit[16] = {0, 0, 0x02, 0x04, 0x08, 0, 0, 0, 0x10};
  return code == kEmcyErrorReset ? 0 : static_cast<std::uint8_t>(0x01 | kClassBit[code >> 12]);
}

// Counts the codec's verdict on a frame; the decoded value, or null when it was rejected.
template <class T>
const T* counted(protocol::RejectCounters& counters, const protocol::Decoded<T>& d) {
  if (d.ok()) {
    counters.count_accepted();
  } else {
    counters.count_rejected(d.reason());
  }
  return d.get();
}

constexpr bool is_transient(State s) {
  return s == State::kQuickStopActive || s == State::kFaultReactionActive;
}

}  // namespace

ConfigStatus SimCia402DriveOptions::validate() const {
  if (const ConfigStatus c = conversion.validate(); !c.ok()) return c;
  if (const ConfigStatus c = torque_scale.validate(); !c.ok()) return c;
  if (const ConfigStatus c = encoder_scale.validate(); !c.ok()) return c;
  if (std::isnan(torque_limit_Nm)) return {ConfigError::kNonFinite, "drive.torque_limit_Nm"};
  if (!(torque_limit_Nm > 0.0)) return {ConfigError::kNotPositive, "drive.torque_limit_Nm"};
  return {};
}

SimCia402Drive::SimCia402Drive(hal::CanBus& can, std::uint8_t node_id,
                               const SimCia402DriveOptions& options, std::uint64_t start_us)
    : can_(&can),
      node_id_(node_id),
      options_(options),
      boot_done_us_(start_us),
      now_us_(start_us),
      next_heartbeat_us_(start_us) {
  config_ = options_.validate();
  if (config_.ok() && !c4::is_valid_node(node_id))
    config_ = {ConfigError::kOutOfRange, "drive.node_id"};
  if (!config_.ok()) state_ = State::kNotReadyToSwitchOn;
}

std::uint16_t SimCia402Drive::statusword() const {
  const std::uint16_t extra = state_ == State::kNotReadyToSwitchOn
                                  ? kStatuswordRemote
                                  : kStatuswordRemote | kStatuswordVoltageEnabled;
  return static_cast<std::uint16_t>(c4::statusword_of(state_) | extra);
}

void SimCia402Drive::finish_boot(std::uint64_t at_us) {
  if (!booting_ || at_us < boot_done_us_) return;
  booting_ = false;
  if (state_ == State::kNotReadyToSwitchOn) state_ = State::kSwitchOnDisabled;
}

void SimCia402Drive::observe_time(std::uint64_t now_us) {
  if (now_us > now_us_) now_us_ = now_us;
  finish_boot(now_us_);
}

void SimCia402Drive::process_rx(std::uint64_t now_us) {
  observe_time(now_us);
  if (!config_.ok()) return;
  hal::CanFrame f;
  while (can_->receive(f) == hal::IoResult::kOk) {
    const std::uint64_t at_us = f.timestamp_ticks;
    finish_boot(at_us);
    // A frame that arrived before the (re)boot finished was lost to the booting drive.
    if (at_us < boot_done_us_) {
      ++counters_.frames_discarded_booting;
      continue;
    }
    check_rpdo_timeout(at_us);  // the timeout may have expired before this frame arrived
    handle(f, at_us);
  }
  finish_boot(now_us_);
  check_rpdo_timeout(now_us_);
}

void SimCia402Drive::handle(const hal::CanFrame& f, std::uint64_t at_us) {
  if (f.is_extended() || f.is_error() || f.id > hal::kMaxStandardId) return;  // not CANopen
  const c4::CobId cob = c4::classify(f.id);
  if (cob.function == c4::Function::kNmt) return on_nmt(f, at_us);
  if (cob.function == c4::Function::kSync) return on_sync(f);
  if ((f.id & c4::kNodeMask) != node_id_) return;  // another node's
  if (cob.function == c4::Function::kRpdo1) return on_rpdo1(f, at_us);
  // A function on our id that this drive does not consume (what it sends itself, from a node
  // with a clashing id; RPDO2..4; SDO).
  rx_counters_.count_rejected(f.is_rtr() ? protocol::RejectReason::kRtr
                                         : protocol::RejectReason::kUnknownId);
}

void SimCia402Drive::on_nmt(const hal::CanFrame& f, std::uint64_t at_us) {
  const auto d = c4::decode_nmt(f);
  if (d.ok() && d.get()->node != 0 && d.get()->node != node_id_) return;  // another node's
  const c4::Nmt* nmt = counted(rx_counters_, d);
  if (nmt == nullptr) return;
  switch (nmt->command) {
    case c4::NmtCommand::kStart:
      nmt_ = NmtState::kOperational;
      return;
    case c4::NmtCommand::kStop:
      leave_operational();
      nmt_ = NmtState::kStopped;
      return;
    case c4::NmtCommand::kEnterPreOperational:
      leave_operational();
      nmt_ = NmtState::kPreOperational;
      return;
    case c4::NmtCommand::kResetNode:
      reboot_at(at_us);
      return;
    case c4::NmtCommand::kResetCommunication:
      leave_operational();
      nmt_ = NmtState::kPreOperational;
      bootup_pending_ = true;
      if (at_us > boot_done_us_) boot_done_us_ = at_us;
      return;
  }
}

void SimCia402Drive::on_sync(const hal::CanFrame& f) {
  if (counted(rx_counters_, c4::decode_sync(f)) == nullptr) return;
  // A transient state reported at the previous SYNC completes now (transitions 12 and 14).
  if (transient_synced_ && state_ == State::kQuickStopActive) state_ = State::kSwitchOnDisabled;
  if (transient_synced_ && state_ == State::kFaultReactionActive) state_ = State::kFault;
  if (nmt_ == NmtState::kOperational) {
    ++counters_.syncs_handled;
    if (rpdo_pending_) {
      rpdo_pending_ = false;
      apply_rpdo(pending_);
    }
    send_tpdos();
  }
  transient_synced_ = is_transient(state_);
}

void SimCia402Drive::on_rpdo1(const hal::CanFrame& f, std::uint64_t at_us) {
  const auto d = c4::decode_rpdo1(f);
  const c4::RxPdo1* p = counted(rx_counters_, d);
  if (p == nullptr) return;
  if (nmt_ != NmtState::kOperational) {
    ++counters_.rpdos_not_operational;
    return;
  }
  if (rpdo_pending_) ++counters_.rpdos_overwritten;
  pending_ = *p;
  rpdo_pending_ = true;
  last_rpdo_us_ = at_us;
}

void SimCia402Drive::apply_rpdo(const c4::RxPdo1& p) {
  ++counters_.rpdos_applied;
  const Command cmd = c4::command_of(p.controlword, controlword_);
  controlword_ = p.controlword;
  step(cmd);
  if (!armed()) {
    applied_motor_Nm_ = 0.0;
    ++counters_.torque_commands_ignored;
    return;
  }
  const double wire_Nm = static_cast<double>(options_.torque_scale.to_Nm(p.target_torque_permille));
  const double limit = options_.torque_limit_Nm;
  applied_motor_Nm_ = wire_Nm > limit ? limit : (wire_Nm < -limit ? -limit : wire_Nm);
  if (applied_motor_Nm_ != wire_Nm) ++counters_.torque_commands_clipped;
  ++counters_.torque_commands_applied;
}

void SimCia402Drive::step(Command cmd) {
  const bool disable = cmd == Command::kDisableVoltage;
  const bool quick_stop = cmd == Command::kQuickStop;
  switch (state_) {
    case State::kSwitchOnDisabled:
      if (cmd == Command::kShutdown) state_ = State::kReadyToSwitchOn;  // 2
      return;
    case State::kReadyToSwitchOn:
      if (cmd == Command::kSwitchOn) state_ = State::kSwitchedOn;               // 3
      if (cmd == Command::kEnableOperation) state_ = State::kOperationEnabled;  // 3 + 4
      if (disable || quick_stop) state_ = State::kSwitchOnDisabled;             // 7
      return;
    case State::kSwitchedOn:
      if (cmd == Command::kEnableOperation) state_ = State::kOperationEnabled;  // 4
      if (cmd == Command::kShutdown) state_ = State::kReadyToSwitchOn;          // 6
      if (disable || quick_stop) state_ = State::kSwitchOnDisabled;             // 10
      return;
    case State::kOperationEnabled:
      if (cmd == Command::kSwitchOn) state_ = State::kSwitchedOn;       // 5, disable operation
      if (cmd == Command::kShutdown) state_ = State::kReadyToSwitchOn;  // 8
      if (disable) state_ = State::kSwitchOnDisabled;                   // 9
      if (quick_stop) state_ = State::kQuickStopActive;                 // 11
      return;
    case State::kQuickStopActive:
      if (disable) state_ = State::kSwitchOnDisabled;  // 12 at once (else at the next SYNC)
      return;
    case State::kFault:
      if (cmd == Command::kFaultReset) {  // 15
        state_ = State::kSwitchOnDisabled;
        error_code_ = kEmcyErrorReset;
        send_emcy(kEmcyErrorReset);
      }
      return;
    default:  // not ready to switch on, fault reaction active: the controlword is not obeyed
      return;
  }
}

void SimCia402Drive::send_tpdos() {
  c4::TxPdo1 p1;
  p1.statusword = statusword();
  p1.torque_actual_permille =
      options_.torque_scale.to_permille(static_cast<float>(applied_motor_torque_Nm()))
          .value_or(std::int16_t{0});
  send(c4::encode_tpdo1(node_id_, p1));
  ++counters_.tpdo1_sent;

  constexpr double kRevPerRad = 0.5 / std::numbers::pi;
  const double gear = options_.conversion.gear_ratio;
  const double rev = (motor_angle_rad_ - options_.conversion.joint_offset_rad) * gear * kRevPerRad;
  const double rev_s = motor_velocity_rad_s_ * gear * kRevPerRad;
  if (!std::isfinite(rev) || !std::isfinite(rev_s)) {
    ++counters_.feedback_not_finite;
    return;
  }
  const c4::TxPdo2 p2{options_.encoder_scale.counts_of_rev(rev),
                      options_.encoder_scale.counts_s_of_rev_s(rev_s)};
  send(c4::encode_tpdo2(node_id_, p2));
  ++counters_.tpdo2_sent;
}

void SimCia402Drive::leave_operational() {
  if (nmt_ != NmtState::kOperational) return;
  if (state_ == State::kOperationEnabled || state_ == State::kQuickStopActive)
    state_ = State::kSwitchOnDisabled;  // 0x6007 = 2: disable voltage
  applied_motor_Nm_ = 0.0;
  controlword_ = 0;
  rpdo_pending_ = false;
}

void SimCia402Drive::enter_fault(std::uint16_t code) {
  ++counters_.errors_raised;
  error_code_ = code;
  applied_motor_Nm_ = 0.0;
  if (state_ != State::kFault && state_ != State::kFaultReactionActive) {
    state_ = State::kFaultReactionActive;  // 13
    transient_synced_ = false;
  }
  send_emcy(code);
}

void SimCia402Drive::check_rpdo_timeout(std::uint64_t at_us) {
  if (!armed() || options_.rpdo_timeout_us == 0) return;
  if (at_us >= last_rpdo_us_ + options_.rpdo_timeout_us) {
    ++counters_.rpdo_timeouts;
    enter_fault(kEmcyRpdoTimeout);
  }
}

void SimCia402Drive::send_emcy(std::uint16_t code) {
  if (booting_ || nmt_ == NmtState::kStopped) {
    ++counters_.emcy_suppressed;
    return;
  }
  c4::Emcy e;
  e.error_code = code;
  e.error_register = error_register_of(code);
  send(c4::encode_emcy(node_id_, e));
  ++counters_.emcy_sent;
}

void SimCia402Drive::send(const hal::CanFrame& f) {
  if (!config_.ok()) return;
  if (can_->send(f) != hal::IoResult::kOk) ++counters_.tx_refused;
}

void SimCia402Drive::publish_due(std::uint64_t now_us, double motor_angle_rad,
                                 double motor_velocity_rad_s) {
  observe_time(now_us);
  motor_angle_rad_ = motor_angle_rad;
  motor_velocity_rad_s_ = motor_velocity_rad_s;
  if (booting_ || !config_.ok() || now_us_ < boot_done_us_) return;
  const std::uint32_t period = options_.heartbeat_period_us;
  if (bootup_pending_) {
    send(c4::encode_heartbeat(node_id_, NmtState::kBootUp));
    ++counters_.bootups_sent;
    bootup_pending_ = false;
    next_heartbeat_us_ = boot_done_us_ + period;
  } else if (period > 0 && now_us_ >= next_heartbeat_us_) {
    send(c4::encode_heartbeat(node_id_, nmt_));
    ++counters_.heartbeats_sent;
  }
  if (period > 0)
    while (next_heartbeat_us_ <= now_us_) next_heartbeat_us_ += period;
}

void SimCia402Drive::reboot_at(std::uint64_t at_us) {
  booting_ = options_.boot_time_us > 0;
  state_ = booting_ ? State::kNotReadyToSwitchOn : State::kSwitchOnDisabled;
  nmt_ = NmtState::kPreOperational;
  error_code_ = 0;
  controlword_ = 0;
  rpdo_pending_ = false;
  transient_synced_ = false;
  applied_motor_Nm_ = 0.0;
  boot_done_us_ = at_us + options_.boot_time_us;
  bootup_pending_ = true;
}

void SimCia402Drive::reboot() {
  if (config_.ok()) reboot_at(now_us_);
}

void SimCia402Drive::inject_error(std::uint16_t emcy_error_code) {
  if (config_.ok()) enter_fault(emcy_error_code);
}

}  // namespace fj::sim
