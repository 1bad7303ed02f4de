#pragma once
// The loop's supervisor: one state machine, one latched fault (fj::Fault, hal/fault.hpp).
//
//   Boot ──(options valid)──▶ WaitForDrives ──(all heartbeats, no drive error, feedback fresh,
//        │                          ▲          auto_enable or request_enable)──▶ Enable
//        └─(invalid options: kInvalidConfig, stays in Boot)                        │
//                                   │                      (every drive enabled)    │
//   Fault ◀── any 3xx fault ── Run ◀───────────────────────────────────────────────┘
//     │                        │  ▲
//     │                        │  └── request_resume(), feedback fresh again, reference not
//     │                        │      starved (resumes the run: the controller restarts; a
//     │                        │      streamed reference keeps the sender's clock)
//     │                        └──▶ SafeStop (2xx: stale feedback, deadline overrun,
//     │                                       deflection out of range, reference starved,
//     │                                       reference far from the arm at a run start;
//     │                                       a 3xx there, e.g. a drive no longer enabled,
//     │                                       escalates to Fault)
//     └── request_recovery() made in Fault, on a tick whose clock advanced and after the
//         fault's Estop went out: fault reset (and bus-off recovery) ──▶ WaitForDrives
//         (while a drive still reports an error there, the reset is repeated every
//          enable_retry_ticks until Enable; no error is ever cleared without a request)
//
// Reactions: Run sends the controller's torque; Enable and SafeStop send zero torque (drives
// stay armed, their watchdogs stay fed); entering Fault disables every drive, repeated every
// estop_repeat_ticks while in Fault. A 3xx fault raised in SafeStop escalates to Fault. The first
// latched fault is kept until recovery; later ones are counted.
#include <cstdint>

#include "fj/hal/fault.hpp"
#include "fj/hal/tick.hpp"

namespace fj {

// Stable numbers (logs, summaries).
enum class LoopState : std::uint8_t {
  kBoot = 0,
  kWaitForDrives = 1,
  kEnable = 2,
  kRun = 3,
  kSafeStop = 4,
  kFault = 5,
};

constexpr const char* describe(LoopState s) {
  switch (s) {
    case LoopState::kBoot: return "Boot";
    case LoopState::kWaitForDrives: return "WaitForDrives";
    case LoopState::kEnable: return "Enable";
    case LoopState::kRun: return "Run";
    case LoopState::kSafeStop: return "SafeStop";
    case LoopState::kFault: return "Fault";
  }
  return "unknown";
}

// What the loop observed this tick, before running the controller.
struct SupervisorInputs {
  Tick now = 0;
  bool options_valid = true;
  bool all_heartbeats_fresh = false;
  bool any_drive_error = false;
  bool all_drives_enabled = false;
  bool feedback_fresh = false;
  bool bus_off = false;
  // The controller's streamed reference has no waypoints, or ran out: in Run a fault; in
  // WaitForDrives the drives are not enabled (no torque without a reference to follow).
  bool reference_starved = false;
  std::uint32_t missed_ticks = 0;  // periods skipped since the previous tick
  bool clock_stalled = false;      // `now` did not advance past the previous tick's
};

struct SupervisorActions {
  // Requests to every drive, through the DriveBus (hal/drive.hpp: DriveCommand).
  bool send_enable = false;        // enable closed-loop torque control
  bool send_torque = false;        // the controller's torque (state Run)
  bool send_zero_torque = false;   // zero torque (Enable, SafeStop)
  bool send_estop = false;         // disable now (ODrive Estop, CiA 402 quick stop)
  bool send_clear_errors = false;  // fault reset
  bool recover_bus = false;        // ask the CAN controller to leave bus-off
  bool start_run = false;          // reset the controller and its clock: t = 0 now
  bool resume_run = false;         // reset the controller after a safe stop (the loop decides
                                   // whether the clock restarts: not for a streamed reference)
};

struct SupervisorTimeouts {
  std::uint32_t heartbeat_timeout_ticks = 250;
  std::uint32_t enable_timeout_ticks = 1000;
  std::uint32_t enable_retry_ticks = 50;
  std::uint32_t max_missed_ticks = 2;
  std::uint32_t estop_repeat_ticks = 100;
  bool auto_enable = true;
};

class Supervisor {
 public:
  explicit Supervisor(const SupervisorTimeouts& t) : t_(t) {}

  LoopState state() const { return state_; }
  Fault latched_fault() const { return latched_; }
  std::uint32_t faults_raised() const { return faults_raised_; }
  std::uint32_t transitions() const { return transitions_; }

  /// Context: any (sets a flag read by the next update()).
  void request_enable() { enable_requested_ = true; }
  void request_resume() { resume_requested_ = true; }
  void request_recovery() { recovery_requested_ = true; }

  // Raise a fault observed this tick (also used for faults found after the controller ran).
  void raise(Fault f, Tick now) {
    if (f == Fault::kNone || !is_latched(f)) return;
    if (faults_raised_ != 0xFFFFFFFFu) ++faults_raised_;
    const bool hard = severity(f) >= FaultSeverity::kFault;
    if (state_ == LoopState::kFault) return;
    if (state_ == LoopState::kSafeStop && !hard) return;
    if (state_ == LoopState::kBoot && !hard) return;
    latched_ = f;
    enter(hard ? LoopState::kFault : LoopState::kSafeStop, now);
    pending_estop_ = hard;
  }

  SupervisorActions update(const SupervisorInputs& in) {
    SupervisorActions a;
    const Tick in_state = ticks_since(in.now, entered_);
    if (!in.options_valid) {
      latched_ = Fault::kInvalidConfig;
      state_ = LoopState::kBoot;
      return a;
    }
    // A clock that does not advance stops every time limit: a fault in every state.
    if (in.clock_stalled) raise(Fault::kClockNotAdvancing, in.now);
    // Faults that apply in every active state.
    // In WaitForDrives a drive error, a missing heartbeat or bus-off only block enabling (after a
    // recovery request the CAN controller needs a moment to rejoin the bus).
    if (state_ == LoopState::kRun || state_ == LoopState::kEnable || state_ == LoopState::kSafeStop) {
      if (in.bus_off) raise(Fault::kBusOff, in.now);
      if (in.any_drive_error) raise(Fault::kDriveReportsError, in.now);
      if (!in.all_heartbeats_fresh) raise(Fault::kDriveHeartbeatLost, in.now);
    }
    // SafeStop holds the drives enabled at zero torque: one that drops out of enabled there
    // could never be resumed (resume needs every drive enabled), so it is a fault too, which
    // recovery can then clear.
    if (state_ == LoopState::kRun || state_ == LoopState::kSafeStop)
      if (!in.all_drives_enabled) raise(Fault::kDriveLeftClosedLoop, in.now);
    if (state_ == LoopState::kRun) {
      if (!in.feedback_fresh) raise(Fault::kFeedbackStale, in.now);
      if (in.missed_ticks > t_.max_missed_ticks) raise(Fault::kDeadlineOverrun, in.now);
      if (in.reference_starved) raise(Fault::kReferenceStarved, in.now);
    }

    switch (state_) {
      case LoopState::kBoot:
        enter(LoopState::kWaitForDrives, in.now);
        break;
      case LoopState::kWaitForDrives:
        if (in.all_heartbeats_fresh && !in.any_drive_error && in.feedback_fresh && !in.bus_off &&
            !in.reference_starved && (t_.auto_enable || enable_requested_)) {
          enable_requested_ = false;
          recovering_ = false;
          enter(LoopState::kEnable, in.now);
          a.send_enable = true;
        } else if (recovering_ && in.any_drive_error && in_state > 0 &&
                   in_state % t_.enable_retry_ticks == 0) {
          // The operator asked to recover and a drive still reports an error: the Clear_Errors
          // may have been lost (e.g. sent while bus-off) or the drive raised one since (its
          // watchdog fired while we could not send). Retry, only within this recovery.
          a.send_clear_errors = true;
        }
        break;
      case LoopState::kEnable:
        a.send_zero_torque = true;
        if (in.all_drives_enabled && in.feedback_fresh) {
          enter(LoopState::kRun, in.now);
          a.start_run = true;
          a.send_zero_torque = false;
          a.send_torque = true;
        } else if (in_state >= t_.enable_timeout_ticks) {
          raise(Fault::kDriveEnableTimeout, in.now);
        } else if (in_state % t_.enable_retry_ticks == 0) {
          a.send_enable = true;
        }
        break;
      case LoopState::kRun:
        a.send_torque = true;
        break;
      case LoopState::kSafeStop:
        a.send_zero_torque = true;
        if (resume_requested_ && in.feedback_fresh && in.all_drives_enabled && !in.reference_starved) {
          resume_requested_ = false;
          latched_ = Fault::kNone;
          enter(LoopState::kRun, in.now);
          a.resume_run = true;
          a.send_zero_torque = false;
          a.send_torque = true;
        }
        break;
      case LoopState::kFault:
        // The Estop a fault owes the drives goes out before any recovery (a recovery on the
        // fault's own tick would leave the drives holding their last torque).
        if (recovery_requested_ && !in.clock_stalled && !pending_estop_) {
          recovery_requested_ = false;
          recovering_ = true;
          latched_ = Fault::kNone;
          a.send_clear_errors = true;
          a.recover_bus = true;
          enter(LoopState::kWaitForDrives, in.now);
        } else if (pending_estop_ || in_state % t_.estop_repeat_ticks == 0) {
          a.send_estop = true;
        }
        pending_estop_ = false;
        break;
    }
    // A fault raised during this update (e.g. enable timeout) must stop torque at once.
    if (state_ == LoopState::kFault) {
      a.send_torque = a.send_zero_torque = a.start_run = a.resume_run = false;
      if (pending_estop_) a.send_estop = true;
      pending_estop_ = false;
    } else if (state_ == LoopState::kSafeStop) {
      a.send_torque = a.start_run = a.resume_run = false;
      a.send_zero_torque = true;
    }
    return a;
  }

 private:
  // A request counts only when made in the state it leaves: entering Fault forgets an earlier
  // recovery request, entering SafeStop an earlier resume request.
  void enter(LoopState s, Tick now) {
    if (s != state_ && s == LoopState::kFault) recovery_requested_ = false;
    if (s != state_ && s == LoopState::kSafeStop) resume_requested_ = false;
    if (s != state_ && transitions_ != 0xFFFFFFFFu) ++transitions_;
    state_ = s;
    entered_ = now;
  }

  SupervisorTimeouts t_;
  LoopState state_ = LoopState::kBoot;
  Fault latched_ = Fault::kNone;
  Tick entered_ = 0;
  std::uint32_t faults_raised_ = 0;
  std::uint32_t transitions_ = 0;
  bool enable_requested_ = false;
  bool resume_requested_ = false;
  bool recovery_requested_ = false;
  bool recovering_ = false;  // between request_recovery() and the next Enable
  bool pending_estop_ = false;
};

}  // namespace fj
