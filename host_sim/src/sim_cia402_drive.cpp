// SimCia402Drive: NMT, the SYNC-paced CiA 402 state machine, torque hold, the RPDO timeout,
// the cyclic frames, the object dictionary and the SDO server of sim_cia402_drive.hpp.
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

using canopen::SdoAbort;
constexpr std::uint32_t abort_code(SdoAbort a) { return static_cast<std::uint32_t>(a); }

// Object indices this drive gives a meaning to (CiA 301 / CiA 402).
constexpr std::uint16_t kOdErrorRegister = 0x1001;
constexpr std::uint16_t kOdHeartbeat = 0x1017;
constexpr std::uint16_t kOdIdentity = 0x1018;
constexpr std::uint16_t kOdRpdoComm = 0x1400;  // RPDO1..4: 0x1400..0x1403
constexpr std::uint16_t kOdRpdoMap = 0x1600;
constexpr std::uint16_t kOdTpdoComm = 0x1800;
constexpr std::uint16_t kOdTpdoMap = 0x1A00;
constexpr std::uint16_t kOdErrorCode = 0x603F;
constexpr std::uint16_t kOdControlword = 0x6040;
constexpr std::uint16_t kOdStatusword = 0x6041;
constexpr std::uint16_t kOdMode = 0x6060;
constexpr std::uint16_t kOdModeDisplay = 0x6061;
constexpr std::uint16_t kOdPositionActual = 0x6064;
constexpr std::uint16_t kOdVelocityActual = 0x606C;
constexpr std::uint16_t kOdRatedTorque = 0x6076;
constexpr std::uint16_t kOdTorqueActual = 0x6077;
constexpr std::uint8_t kSubCobId = 1;
constexpr std::uint8_t kSubEventTimer = 5;
constexpr std::uint32_t kCobIdInvalid = 0x8000'0000u;
constexpr std::uint32_t kCobIdExtended = 0x2000'0000u;
constexpr std::int8_t kModeCst = 10;

// flexjoint's mapping (fj/protocol/cia402.hpp): index << 16 | sub << 8 | bits.
constexpr std::uint32_t kRpdo1Mapping[2] = {0x6040'0010, 0x6071'0010};
constexpr std::uint32_t kTpdo1Mapping[2] = {0x6041'0010, 0x6077'0010};
constexpr std::uint32_t kTpdo2Mapping[2] = {0x6064'0020, 0x606C'0020};

constexpr bool is_pdo_comm(std::uint16_t i) {
  return (i >= kOdRpdoComm && i < kOdRpdoComm + 4) || (i >= kOdTpdoComm && i < kOdTpdoComm + 4);
}
constexpr bool is_pdo_map(std::uint16_t i) {
  return (i >= kOdRpdoMap && i < kOdRpdoMap + 4) || (i >= kOdTpdoMap && i < kOdTpdoMap + 4);
}

std::uint32_t le32(const std::uint8_t* b) {
  return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
         static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
}

}  // namespace

ConfigStatus SimCia402DriveOptions::validate() const {
  if (const ConfigStatus c = conversion.validate(); !c.ok()) return c;
  if (const ConfigStatus c = torque_scale.validate(); !c.ok()) return c;
  if (const ConfigStatus c = encoder_scale.validate(); !c.ok()) return c;
  if (std::isnan(torque_limit_Nm)) return {ConfigError::kNonFinite, "drive.torque_limit_Nm"};
  if (!(torque_limit_Nm > 0.0)) return {ConfigError::kNotPositive, "drive.torque_limit_Nm"};
  if (!factory_defaults && heartbeat_period_us / 1000 > 0xFFFF)
    return {ConfigError::kOutOfRange, "drive.heartbeat_period_us (0x1017 is u16 ms)"};
  if (!factory_defaults && rpdo_timeout_us / 1000 > 0xFFFF)
    return {ConfigError::kOutOfRange, "drive.rpdo_timeout_us (0x1400 sub 5 is u16 ms)"};
  if (sdo_timeout_us == 0) return {ConfigError::kNotPositive, "drive.sdo_timeout_us"};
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
  if (config_.ok()) {
    const ConfigStatus c = od_.init(options_.object_dictionary, node_id);
    if (!c.ok()) config_ = {c.error, "drive.object_dictionary (too large, or a default outside its limits)"};
  }
  if (!config_.ok()) {
    state_ = State::kNotReadyToSwitchOn;
    return;
  }
  load_boot_values(false);
}

void SimCia402Drive::load_boot_values(bool communication_only) {
  for (std::size_t i = 0; i < od_.size(); ++i) {
    const auto& e = od_.entry(static_cast<int>(i));
    if (!communication_only || (e.index >= 0x1000 && e.index < 0x2000))
      od_.set(static_cast<int>(i), canopen::ObjectDictionary::default_of(e, node_id_));
  }
  if (options_.faults.wrong_identity)
    od_.put(kOdIdentity, 2, od_.get(kOdIdentity, 2) + 1);
  if (options_.factory_defaults) {
    heartbeat_period_us_ = od_.get(kOdHeartbeat, 0) * 1000u;
    rpdo_timeout_us_ = od_.get(kOdRpdoComm, kSubEventTimer) * 1000u;
    if (!communication_only) torque_scale_ = {od_.get(kOdRatedTorque, 0, 1000)};
  } else {
    heartbeat_period_us_ = options_.heartbeat_period_us;
    rpdo_timeout_us_ = options_.rpdo_timeout_us;
    od_.put(kOdHeartbeat, 0, heartbeat_period_us_ / 1000);
    od_.put(kOdRpdoComm, kSubEventTimer, rpdo_timeout_us_ / 1000);
    if (!communication_only) {
      torque_scale_ = options_.torque_scale;
      od_.put(kOdRatedTorque, 0, torque_scale_.rated_torque_mNm);
      od_.put(kOdMode, 0, static_cast<std::uint8_t>(kModeCst));
    }
  }
  tpdo_syncs_[0] = tpdo_syncs_[1] = 0;
  sdo_phase_ = SdoPhase::kIdle;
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
  sdo_check_timeout(now_us_);
}

void SimCia402Drive::handle(const hal::CanFrame& f, std::uint64_t at_us) {
  if (f.is_extended() || f.is_error() || f.id > hal::kMaxStandardId) return;  // not CANopen
  const c4::CobId cob = c4::classify(f.id);
  if (cob.function == c4::Function::kNmt) return on_nmt(f, at_us);
  if (cob.function == c4::Function::kSync) return on_sync(f);
  if ((f.id & c4::kNodeMask) != node_id_) return;  // another node's
  if (cob.function == c4::Function::kRpdo1) return on_rpdo1(f, at_us);
  if (f.id == 0x600u + node_id_) return on_sdo(f, at_us);
  // A function on our id that this drive does not consume (what it sends itself, from a node
  // with a clashing id; RPDO2..4; its own SDO responses).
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
      load_boot_values(true);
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
  if (!rpdo1_enabled()) {
    ++counters_.rpdos_disabled;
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
  od_.put(0x6071, 0, static_cast<std::uint16_t>(p.target_torque_permille));
  if (!armed() || mode_of_operation() != kModeCst) {
    applied_motor_Nm_ = 0.0;
    ++counters_.torque_commands_ignored;
    return;
  }
  const double wire_Nm = static_cast<double>(torque_scale_.to_Nm(p.target_torque_permille));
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
  // Transmission type n: every n-th SYNC (a value outside 1..240 cannot be written).
  bool due[2] = {false, false};
  for (int k = 0; k < 2; ++k) {
    if (!tpdo_enabled(k)) continue;
    const std::uint32_t n = od_.get(static_cast<std::uint16_t>(kOdTpdoComm + k), 2, 1);
    if (++tpdo_syncs_[k] >= n) {
      tpdo_syncs_[k] = 0;
      due[k] = true;
    }
  }
  if (due[0]) {
    c4::TxPdo1 p1;
    p1.statusword = statusword();
    p1.torque_actual_permille =
        torque_scale_.to_permille(static_cast<float>(applied_motor_torque_Nm())).value_or(std::int16_t{0});
    send(c4::encode_tpdo1(node_id_, p1));
    ++counters_.tpdo1_sent;
  }
  if (!due[1]) return;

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
  if (!armed() || rpdo_timeout_us_ == 0) return;
  if (at_us >= last_rpdo_us_ + rpdo_timeout_us_) {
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
  const std::uint32_t period = heartbeat_period_us_;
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
  load_boot_values(false);
}

void SimCia402Drive::reboot() {
  if (config_.ok()) reboot_at(now_us_);
}

void SimCia402Drive::inject_error(std::uint16_t emcy_error_code) {
  if (config_.ok()) enter_fault(emcy_error_code);
}

// ---- object dictionary ------------------------------------------------------------------------

std::int8_t SimCia402Drive::mode_of_operation() const {
  return static_cast<std::int8_t>(od_.get(kOdMode, 0) & 0xFFu);
}

bool SimCia402Drive::pdo_enabled(std::uint16_t comm, std::uint16_t map, std::uint32_t cob_base,
                                 const std::uint32_t (&mapping)[2]) const {
  const std::uint32_t cob = od_.get(comm, kSubCobId, cob_base + node_id_);
  if ((cob & kCobIdInvalid) != 0) return false;
  return od_.get(map, 0, 2) == 2 && od_.get(map, 1, mapping[0]) == mapping[0] &&
         od_.get(map, 2, mapping[1]) == mapping[1];
}

bool SimCia402Drive::rpdo1_enabled() const {
  return pdo_enabled(kOdRpdoComm, kOdRpdoMap, c4::kCobIdRpdo1Base, kRpdo1Mapping);
}

bool SimCia402Drive::tpdo_enabled(int k) const {
  return k == 0 ? pdo_enabled(kOdTpdoComm, kOdTpdoMap, c4::kCobIdTpdo1Base, kTpdo1Mapping)
                : pdo_enabled(kOdTpdoComm + 1, kOdTpdoMap + 1, c4::kCobIdTpdo2Base, kTpdo2Mapping);
}

std::uint32_t SimCia402Drive::live_value(int i) const {
  const canopen::ObjectEntry& e = od_.entry(i);
  if (e.subindex != 0) return od_.value(i);
  constexpr double kRevPerRad = 0.5 / std::numbers::pi;
  const double gear = options_.conversion.gear_ratio;
  switch (e.index) {
    case kOdErrorRegister: return error_register_of(error_code_);
    case kOdErrorCode: return error_code_;
    case kOdControlword: return controlword_;
    case kOdStatusword: return statusword();
    case kOdModeDisplay: return od_.get(kOdMode, 0);
    case kOdTorqueActual:
      return static_cast<std::uint16_t>(
          torque_scale_.to_permille(static_cast<float>(applied_motor_torque_Nm())).value_or(std::int16_t{0}));
    case kOdPositionActual: {
      const double rev = (motor_angle_rad_ - options_.conversion.joint_offset_rad) * gear * kRevPerRad;
      return std::isfinite(rev) ? static_cast<std::uint32_t>(options_.encoder_scale.counts_of_rev(rev)) : 0u;
    }
    case kOdVelocityActual: {
      const double rev_s = motor_velocity_rad_s_ * gear * kRevPerRad;
      return std::isfinite(rev_s) ? static_cast<std::uint32_t>(options_.encoder_scale.counts_s_of_rev_s(rev_s))
                                  : 0u;
    }
    default: return od_.value(i);
  }
}

bool SimCia402Drive::read_object(std::uint16_t index, std::uint8_t sub, std::uint32_t& raw) const {
  const int i = od_.find(index, sub);
  if (i < 0 || od_.entry(i).type == canopen::DataType::kVisibleString) return false;
  raw = live_value(i);
  return true;
}

std::uint32_t SimCia402Drive::write_cob_id(int i, std::uint32_t raw) {
  const canopen::ObjectEntry& e = od_.entry(i);
  const std::uint32_t now = od_.value(i);
  const std::uint32_t predefined = canopen::ObjectDictionary::default_of(e, node_id_) & 0x7FFu;
  if ((raw & kCobIdExtended) != 0) return abort_code(SdoAbort::kInvalidValue);  // 29-bit
  const bool valid_now = (now & kCobIdInvalid) == 0;
  const bool valid_new = (raw & kCobIdInvalid) == 0;
  // CiA 301: the id of a valid PDO is not changed; this drive has only the pre-defined ids.
  if (valid_now && valid_new && (raw & 0x7FFu) != (now & 0x7FFu)) return abort_code(SdoAbort::kInvalidValue);
  if ((raw & 0x7FFu) != predefined) return abort_code(SdoAbort::kInvalidValue);
  od_.set(i, raw);
  return 0;
}

std::uint32_t SimCia402Drive::write_mapping(int i, std::uint32_t raw) {
  const canopen::ObjectEntry& e = od_.entry(i);
  const bool rpdo = e.index < kOdTpdoMap;
  const auto comm = static_cast<std::uint16_t>(e.index - (rpdo ? kOdRpdoMap - kOdRpdoComm : kOdTpdoMap - kOdTpdoComm));
  if ((od_.get(comm, kSubCobId, kCobIdInvalid) & kCobIdInvalid) == 0) return abort_code(SdoAbort::kDeviceState);
  if (e.subindex != 0) {
    if (od_.get(e.index, 0) != 0) return abort_code(SdoAbort::kDeviceState);
    if (raw != 0) {
      const int m = od_.find(static_cast<std::uint16_t>(raw >> 16), static_cast<std::uint8_t>(raw >> 8));
      if (m < 0) return abort_code(SdoAbort::kNotMappable);
      const canopen::ObjectEntry& me = od_.entry(m);
      // CiA 306: an RPDO maps wo, rw, rww objects; a TPDO ro, const, rw, rwr ones.
      const canopen::Access ac = me.access;
      const bool direction_ok = rpdo ? (ac == canopen::Access::kWo || ac == canopen::Access::kRw ||
                                        ac == canopen::Access::kRww)
                                     : (ac == canopen::Access::kRo || ac == canopen::Access::kConst ||
                                        ac == canopen::Access::kRw || ac == canopen::Access::kRwr);
      if (!me.pdo_mappable || !direction_ok || (raw & 0xFFu) != 8u * canopen::size_of(me.type))
        return abort_code(SdoAbort::kNotMappable);
    }
    od_.set(i, raw);
    return 0;
  }
  if (raw != 0) {
    std::uint32_t bits = 0;
    for (std::uint32_t k = 1; k <= raw; ++k) bits += od_.get(e.index, static_cast<std::uint8_t>(k)) & 0xFFu;
    if (bits > 64) return abort_code(SdoAbort::kMappingTooLong);
    const std::uint32_t(*ours)[2] = e.index == kOdRpdoMap       ? &kRpdo1Mapping
                                    : e.index == kOdTpdoMap     ? &kTpdo1Mapping
                                    : e.index == kOdTpdoMap + 1 ? &kTpdo2Mapping
                                                                : nullptr;
    if (ours == nullptr || raw != 2 || od_.get(e.index, 1) != (*ours)[0] || od_.get(e.index, 2) != (*ours)[1])
      return abort_code(SdoAbort::kIncompatible);
  }
  od_.set(i, raw);
  return 0;
}

std::uint32_t SimCia402Drive::write_object(int i, std::uint32_t raw) {
  const canopen::ObjectEntry& e = od_.entry(i);
  if (const std::uint32_t a = canopen::range_abort(e, raw); a != 0) return a;
  if (is_pdo_comm(e.index) && e.subindex == kSubCobId) return write_cob_id(i, raw);
  if (is_pdo_map(e.index)) return write_mapping(i, raw);
  if (e.subindex == 0 && e.index == kOdMode) {
    const auto mode = static_cast<std::int8_t>(raw & 0xFFu);
    if (mode != 0 && mode != kModeCst) return abort_code(SdoAbort::kInvalidValue);
  }
  od_.set(i, raw);
  if (e.index == kOdRpdoComm && e.subindex == kSubEventTimer) {
    rpdo_timeout_us_ = raw * 1000u;
  } else if (e.index >= kOdTpdoComm && e.index < kOdTpdoComm + 2 && e.subindex == 2) {
    tpdo_syncs_[e.index - kOdTpdoComm] = 0;
  } else if (e.subindex == 0 && e.index == kOdHeartbeat) {
    heartbeat_period_us_ = raw * 1000u;
    next_heartbeat_us_ = now_us_ + heartbeat_period_us_;
  } else if (e.subindex == 0 && e.index == kOdRatedTorque) {
    torque_scale_ = {raw};
  } else if (e.subindex == 0 && e.index == kOdControlword) {
    const auto cw = static_cast<std::uint16_t>(raw);
    const Command cmd = c4::command_of(cw, controlword_);
    controlword_ = cw;
    step(cmd);
  }
  return 0;
}

// ---- SDO server (CiA 301 7.2.4) ---------------------------------------------------------------

void SimCia402Drive::sdo_reply(const std::uint8_t (&data)[8]) {
  hal::CanFrame f;
  f.id = 0x580u + node_id_;
  f.dlc = 8;
  for (std::size_t b = 0; b < 8; ++b) f.data[b] = data[b];
  send(f);
  ++counters_.sdo_requests;
}

void SimCia402Drive::sdo_abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code) {
  sdo_phase_ = SdoPhase::kIdle;
  last_sdo_abort_ = code;
  ++counters_.sdo_aborts_sent;
  const std::uint8_t d[8] = {0x80,
                             static_cast<std::uint8_t>(index),
                             static_cast<std::uint8_t>(index >> 8),
                             sub,
                             static_cast<std::uint8_t>(code),
                             static_cast<std::uint8_t>(code >> 8),
                             static_cast<std::uint8_t>(code >> 16),
                             static_cast<std::uint8_t>(code >> 24)};
  sdo_reply(d);
}

void SimCia402Drive::sdo_check_timeout(std::uint64_t at_us) {
  if (sdo_phase_ != SdoPhase::kIdle && at_us >= sdo_last_us_ + options_.sdo_timeout_us)
    sdo_abort(sdo_index_, sdo_sub_, abort_code(SdoAbort::kTimeout));
}

void SimCia402Drive::on_sdo(const hal::CanFrame& f, std::uint64_t at_us) {
  if (f.is_rtr()) {
    rx_counters_.count_rejected(protocol::RejectReason::kRtr);
    return;
  }
  if (f.dlc != 8) {
    rx_counters_.count_rejected(protocol::RejectReason::kWrongDlc);
    return;
  }
  rx_counters_.count_accepted();
  if (nmt_ == NmtState::kStopped || options_.faults.sdo_silent) {
    ++counters_.sdo_ignored;
    return;
  }
  sdo_check_timeout(at_us);
  sdo_last_us_ = at_us;
  const std::uint8_t ccs = f.data[0] >> 5;
  switch (ccs) {
    case 1: return sdo_initiate_download(f);
    case 0: return sdo_download_segment(f);
    case 2: return sdo_initiate_upload(f);
    case 3: return sdo_upload_segment(f);
    case 4: sdo_phase_ = SdoPhase::kIdle; return;  // the client's abort: no answer
    default: {  // block transfers (5, 6) and 7
      const auto index = static_cast<std::uint16_t>(f.data[1] | f.data[2] << 8);
      return sdo_abort(index, f.data[3], abort_code(SdoAbort::kInvalidCommand));
    }
  }
}

void SimCia402Drive::sdo_initiate_download(const hal::CanFrame& f) {
  sdo_phase_ = SdoPhase::kIdle;  // a new request ends any transfer in progress
  const auto index = static_cast<std::uint16_t>(f.data[1] | f.data[2] << 8);
  const std::uint8_t sub = f.data[3];
  const int i = od_.find(index, sub);
  if (i < 0) return sdo_abort(index, sub, od_.absent_abort(index));
  const canopen::ObjectEntry& e = od_.entry(i);
  const bool forced_ro = options_.faults.read_only_index != 0 && options_.faults.read_only_index == index &&
                         options_.faults.read_only_subindex == sub;
  if (!canopen::writable(e.access) || forced_ro) return sdo_abort(index, sub, abort_code(SdoAbort::kReadOnly));
  const std::uint32_t size = canopen::size_of(e.type);  // 1, 2 or 4: strings are constant
  const bool expedited = (f.data[0] & 0x02) != 0;
  const bool size_indicated = (f.data[0] & 0x01) != 0;
  if (expedited) {
    const std::uint32_t n = size_indicated ? 4u - ((f.data[0] >> 2) & 0x03u) : size;
    if (n != size) return sdo_abort(index, sub, abort_code(SdoAbort::kLengthMismatch));
    std::uint32_t raw = le32(&f.data[4]);
    if (size < 4) raw &= (1u << (8 * size)) - 1u;
    if (const std::uint32_t a = write_object(i, raw); a != 0) return sdo_abort(index, sub, a);
    ++counters_.sdo_writes;
  } else {
    const std::uint32_t indicated = size_indicated ? le32(&f.data[4]) : 0;
    if (size_indicated && indicated != size) return sdo_abort(index, sub, abort_code(SdoAbort::kLengthMismatch));
    sdo_phase_ = SdoPhase::kDownload;
    sdo_entry_ = i;
    sdo_size_ = indicated;
    sdo_done_ = 0;
    sdo_toggle_ = false;
  }
  sdo_index_ = index;
  sdo_sub_ = sub;
  const std::uint8_t d[8] = {0x60, f.data[1], f.data[2], sub, 0, 0, 0, 0};
  sdo_reply(d);
}

void SimCia402Drive::sdo_download_segment(const hal::CanFrame& f) {
  if (sdo_phase_ != SdoPhase::kDownload) return sdo_abort(0, 0, abort_code(SdoAbort::kInvalidCommand));
  const bool toggle = (f.data[0] & 0x10) != 0;
  if (toggle != sdo_toggle_) return sdo_abort(sdo_index_, sdo_sub_, abort_code(SdoAbort::kToggleNotAlternated));
  const std::uint32_t n = 7u - ((f.data[0] >> 1) & 0x07u);
  const bool last = (f.data[0] & 0x01) != 0;
  const std::uint32_t size = canopen::size_of(od_.entry(sdo_entry_).type);
  if (sdo_done_ + n > size) return sdo_abort(sdo_index_, sdo_sub_, abort_code(SdoAbort::kLengthMismatch));
  for (std::uint32_t b = 0; b < n; ++b) sdo_buf_[sdo_done_ + b] = f.data[1 + b];
  sdo_done_ += n;
  const std::uint8_t d[8] = {static_cast<std::uint8_t>(0x20 | (toggle ? 0x10 : 0)), 0, 0, 0, 0, 0, 0, 0};
  if (!last) {
    sdo_toggle_ = !sdo_toggle_;
    return sdo_reply(d);
  }
  if (sdo_done_ != size || (sdo_size_ != 0 && sdo_done_ != sdo_size_))
    return sdo_abort(sdo_index_, sdo_sub_, abort_code(SdoAbort::kLengthMismatch));
  std::uint32_t raw = 0;
  for (std::uint32_t b = 0; b < size; ++b) raw |= static_cast<std::uint32_t>(sdo_buf_[b]) << (8 * b);
  sdo_phase_ = SdoPhase::kIdle;
  if (const std::uint32_t a = write_object(sdo_entry_, raw); a != 0) return sdo_abort(sdo_index_, sdo_sub_, a);
  ++counters_.sdo_writes;
  sdo_reply(d);
}

void SimCia402Drive::sdo_initiate_upload(const hal::CanFrame& f) {
  sdo_phase_ = SdoPhase::kIdle;
  const auto index = static_cast<std::uint16_t>(f.data[1] | f.data[2] << 8);
  const std::uint8_t sub = f.data[3];
  const int i = od_.find(index, sub);
  if (i < 0) return sdo_abort(index, sub, od_.absent_abort(index));
  const canopen::ObjectEntry& e = od_.entry(i);
  if (!canopen::readable(e.access)) return sdo_abort(index, sub, abort_code(SdoAbort::kWriteOnly));
  if (e.type == canopen::DataType::kVisibleString) {
    std::uint32_t len = 0;
    while (e.text != nullptr && e.text[len] != '\0') ++len;
    if (len > 4) {  // segmented
      sdo_phase_ = SdoPhase::kUpload;
      sdo_entry_ = i;
      sdo_index_ = index;
      sdo_sub_ = sub;
      sdo_size_ = len;
      sdo_done_ = 0;
      sdo_toggle_ = false;
      const std::uint8_t d[8] = {0x41, f.data[1], f.data[2], sub, static_cast<std::uint8_t>(len),
                                 static_cast<std::uint8_t>(len >> 8), static_cast<std::uint8_t>(len >> 16),
                                 static_cast<std::uint8_t>(len >> 24)};
      return sdo_reply(d);
    }
    std::uint8_t d[8] = {static_cast<std::uint8_t>(0x43 | ((4 - len) << 2)), f.data[1], f.data[2], sub, 0, 0, 0, 0};
    for (std::uint32_t b = 0; b < len; ++b) d[4 + b] = static_cast<std::uint8_t>(e.text[b]);
    return sdo_reply(d);
  }
  const std::uint32_t size = canopen::size_of(e.type);
  const std::uint32_t raw = live_value(i);
  const std::uint8_t d[8] = {static_cast<std::uint8_t>(0x43 | ((4 - size) << 2)),
                             f.data[1],
                             f.data[2],
                             sub,
                             static_cast<std::uint8_t>(raw),
                             static_cast<std::uint8_t>(size > 1 ? raw >> 8 : 0),
                             static_cast<std::uint8_t>(size > 2 ? raw >> 16 : 0),
                             static_cast<std::uint8_t>(size > 2 ? raw >> 24 : 0)};
  sdo_reply(d);
}

void SimCia402Drive::sdo_upload_segment(const hal::CanFrame& f) {
  if (sdo_phase_ != SdoPhase::kUpload) return sdo_abort(0, 0, abort_code(SdoAbort::kInvalidCommand));
  const bool toggle = (f.data[0] & 0x10) != 0;
  if (toggle != sdo_toggle_) return sdo_abort(sdo_index_, sdo_sub_, abort_code(SdoAbort::kToggleNotAlternated));
  const char* text = od_.entry(sdo_entry_).text;
  const std::uint32_t left = sdo_size_ - sdo_done_;
  const std::uint32_t n = left < 7 ? left : 7;
  const bool last = sdo_done_ + n == sdo_size_;
  std::uint8_t d[8] = {static_cast<std::uint8_t>((toggle ? 0x10 : 0) | ((7 - n) << 1) | (last ? 1 : 0)),
                       0, 0, 0, 0, 0, 0, 0};
  for (std::uint32_t b = 0; b < n; ++b) d[1 + b] = static_cast<std::uint8_t>(text[sdo_done_ + b]);
  sdo_done_ += n;
  sdo_toggle_ = !sdo_toggle_;
  if (last) sdo_phase_ = SdoPhase::kIdle;
  sdo_reply(d);
}

}  // namespace fj::sim
