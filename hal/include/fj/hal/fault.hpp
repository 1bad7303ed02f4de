#pragma once
// The one error enum of the firmware. Numbers are stable (logs, summary.json, the wire): never
// renumber, only add. The hundreds digit is the severity band and defines the reaction:
//
//   0        none
//   1xx      limiting  - the loop keeps running; the condition is counted, not latched
//   2xx      safe stop - latched; zero torque is commanded, drives stay armed; cleared on
//                        request once the cause is gone
//   3xx      fault     - latched; drives are sent Estop; recovery is Clear_Errors, then
//                        re-enable on request (Set_Axis_State closed loop)
//   4xx      config    - the firmware refuses to start; fix the configuration
//
// The supervisor implements the reactions; this header only names and ranks the conditions.
#include <cstdint>

namespace fj {

enum class Fault : std::uint16_t {
  kNone = 0,

  kTorqueSaturated = 100,    // a commanded torque was clipped to its limit
  kTorqueSlewLimited = 101,  // a commanded torque step was clipped to the slew limit
  kFrameRejected = 102,      // a received frame failed validation (counted per reason)
  kFeedbackFrameLost = 103,  // a link encoder sequence gap: one or more frames never arrived
  kBusErrorPassive = 104,    // the CAN controller is error-passive (TEC or REC >= 128)

  kFeedbackStale = 200,    // a feedback sample is older than the configured ticks
  kDeadlineOverrun = 201,  // a tick did not finish within its period
  // |q_m - q_l| of a joint beyond LoopOptions::max_deflection_rad: more than the spring can
  // deflect under the torque limit, so a sensor is wrong (an encoder glitch or slip) or the
  // transmission failed. Zero torque rather than acting on it.
  kDeflectionOutOfRange = 202,
  // A streamed reference (fj/trajectory/streamed_reference.hpp) ran out of waypoints: it held
  // the newest one for its hold limit, so the host stopped sending. The reference has come to
  // rest smoothly; the loop stops rather than go on without a plan.
  kReferenceStarved = 203,
  // At a run start (the first, a resume, a restart after recovery) the reference was farther
  // from a measured link angle than LoopOptions::max_start_offset_rad: the law would launch the
  // arm at it (after a safe stop at zero torque the arm has sagged, and a host may have streamed
  // on). Zero torque; resume once the reference starts where the arm is.
  kReferenceFarFromArm = 204,

  kDriveHeartbeatLost = 300,   // no heartbeat from a drive within the configured time
  kDriveReportsError = 301,    // a drive reports an error (ODrive axis error or flag, CiA 402 fault or EMCY)
  kNonFiniteState = 302,       // the estimated state contains a NaN or infinity
  kNonFiniteCommand = 303,     // the controller produced a NaN or infinite torque
  kBusOff = 304,               // the CAN controller went bus-off
  kDriveEnableTimeout = 305,   // a drive did not become enabled (closed-loop torque) in time
  kDriveLeftClosedLoop = 306,  // a running drive reports a state other than enabled
  // The loop's clock did not advance: a tick's `now` equal to or before the previous tick's (a
  // stuck timer, a badly extended counter). Every time limit of the loop counts on it, so
  // nothing timed can be trusted: torque off, drives disabled.
  kClockNotAdvancing = 307,

  kInvalidConfig = 400,  // a configuration struct failed validation
};

enum class FaultSeverity : std::uint8_t {
  kNone = 0,
  kLimiting = 1,
  kSafeStop = 2,
  kFault = 3,
  kConfig = 4,
};

// The band of a fault number; numbers outside every band (a corrupted log entry) rank as kFault,
// the conservative reading.
constexpr FaultSeverity severity(Fault f) {
  const auto n = static_cast<std::uint16_t>(f);
  if (n == 0) return FaultSeverity::kNone;
  switch (n / 100) {
    case 1:
      return FaultSeverity::kLimiting;
    case 2:
      return FaultSeverity::kSafeStop;
    case 3:
      return FaultSeverity::kFault;
    case 4:
      return FaultSeverity::kConfig;
    default:
      return FaultSeverity::kFault;
  }
}

// Latched faults stay set until the documented recovery clears them.
constexpr bool is_latched(Fault f) {
  return severity(f) >= FaultSeverity::kSafeStop;
}

constexpr const char* describe(Fault f) {
  switch (f) {
    case Fault::kNone:
      return "none";
    case Fault::kTorqueSaturated:
      return "torque saturated";
    case Fault::kTorqueSlewLimited:
      return "torque slew limited";
    case Fault::kFrameRejected:
      return "received frame rejected";
    case Fault::kFeedbackFrameLost:
      return "feedback frame lost (sequence gap)";
    case Fault::kBusErrorPassive:
      return "CAN error-passive";
    case Fault::kFeedbackStale:
      return "feedback stale";
    case Fault::kDeadlineOverrun:
      return "deadline overrun";
    case Fault::kDeflectionOutOfRange:
      return "joint deflection out of range";
    case Fault::kReferenceStarved:
      return "streamed reference starved";
    case Fault::kReferenceFarFromArm:
      return "reference far from the arm at run start";
    case Fault::kDriveHeartbeatLost:
      return "drive heartbeat lost";
    case Fault::kDriveReportsError:
      return "drive reports error";
    case Fault::kNonFiniteState:
      return "non-finite state";
    case Fault::kNonFiniteCommand:
      return "non-finite command";
    case Fault::kBusOff:
      return "CAN bus-off";
    case Fault::kDriveEnableTimeout:
      return "drive enable timeout";
    case Fault::kDriveLeftClosedLoop:
      return "drive left closed-loop control";
    case Fault::kClockNotAdvancing:
      return "loop clock not advancing";
    case Fault::kInvalidConfig:
      return "invalid configuration";
  }
  return "unknown fault";
}

constexpr const char* describe(FaultSeverity s) {
  switch (s) {
    case FaultSeverity::kNone:
      return "none";
    case FaultSeverity::kLimiting:
      return "limiting";
    case FaultSeverity::kSafeStop:
      return "safe stop";
    case FaultSeverity::kFault:
      return "fault";
    case FaultSeverity::kConfig:
      return "config";
  }
  return "unknown severity";
}

}  // namespace fj
