#pragma once
// Why a received frame was refused, and the value-or-reason a decoder returns. A rejected
// frame's payload is never exposed: Decoded<T>::get() is null unless the frame was accepted.
#include <cstddef>
#include <cstdint>

#include "fj/hal/can_frame.hpp"

namespace fj::protocol {

// Stable numbers (they index RejectCounters and appear in logs). Checked in this order: frame
// kind (error, extended, RTR, CAN FD where classic is expected), then id, then DLC, then payload.
enum class RejectReason : std::uint8_t {
  kErrorFrame = 0,   // the controller reported an error frame
  kExtendedId = 1,   // a 29-bit id where this bus uses 11-bit ids only
  kRtr = 2,          // a remote request where a data frame is expected
  kUnknownId = 3,    // no message of this bus has that id (or a node that is not configured)
  kWrongDlc = 4,     // DLC differs from the message's (shorter, longer, or > 8)
  kNonFinite = 5,    // a float field is NaN or infinite
  kOutOfRange = 6,   // an integer field is outside its documented range
  kSensorError = 7,  // the sender flagged its own reading invalid
  kFdFormat = 8,     // a CAN FD frame (FDF or BRS set) where the message is classic CAN
  // Well-formed, but a value no arm can have: a velocity beyond LoopOptions::max_velocity_rad_s
  // (a corrupted or misconfigured sender; acting on it would drive the torque to its limit).
  kImplausible = 9,
};

inline constexpr std::size_t kRejectReasonCount = 10;

constexpr const char* describe(RejectReason r) {
  switch (r) {
    case RejectReason::kErrorFrame:
      return "error frame";
    case RejectReason::kExtendedId:
      return "extended id not expected";
    case RejectReason::kRtr:
      return "remote request not expected";
    case RejectReason::kUnknownId:
      return "unknown id";
    case RejectReason::kWrongDlc:
      return "wrong DLC";
    case RejectReason::kNonFinite:
      return "non-finite float";
    case RejectReason::kOutOfRange:
      return "value out of range";
    case RejectReason::kSensorError:
      return "sender flagged its reading invalid";
    case RejectReason::kFdFormat:
      return "CAN FD frame where classic CAN is expected";
    case RejectReason::kImplausible:
      return "implausible value (beyond the loop's plausibility bound)";
  }
  return "unknown reject reason";
}

template <class T>
class Decoded {
 public:
  static constexpr Decoded accept(const T& v) { return Decoded(v); }
  static constexpr Decoded reject(RejectReason r) { return Decoded(r); }

  constexpr bool ok() const { return ok_; }
  // Meaningful only when !ok().
  constexpr RejectReason reason() const { return reason_; }
  // The decoded value, or nullptr when the frame was rejected.
  constexpr const T* get() const { return ok_ ? &value_ : nullptr; }

 private:
  constexpr explicit Decoded(const T& v) : value_(v), ok_(true) {}
  constexpr explicit Decoded(RejectReason r) : reason_(r) {}

  T value_{};
  RejectReason reason_ = RejectReason::kUnknownId;
  bool ok_ = false;
};

// The frame-level checks every 11-bit data frame of this bus must pass, in the documented
// order; returns true and leaves `reason` alone when they pass. `id_matches` is the caller's
// verdict on the identifier. `fd_allowed`: the message may also travel as a CAN FD frame of the
// same length (flexjoint's own link encoder frame); every other message is classic only.
constexpr bool check_data_frame(const hal::CanFrame& f, bool id_matches, std::uint8_t dlc,
                                RejectReason& reason, bool fd_allowed = false) {
  const bool fd_bits = (f.flags & (hal::kCanFlagFd | hal::kCanFlagBrs)) != 0;
  if (f.is_error()) {
    reason = RejectReason::kErrorFrame;
  } else if (f.is_extended()) {
    reason = RejectReason::kExtendedId;
  } else if (f.is_rtr()) {
    reason = RejectReason::kRtr;
  } else if (fd_bits && (!fd_allowed || !f.is_fd())) {
    reason = RejectReason::kFdFormat;  // FD where classic is expected, or BRS without FDF
  } else if (!id_matches || f.id > hal::kMaxStandardId) {
    reason = RejectReason::kUnknownId;
  } else if (f.dlc != dlc) {
    reason = RejectReason::kWrongDlc;
  } else {
    return true;
  }
  return false;
}

}  // namespace fj::protocol
