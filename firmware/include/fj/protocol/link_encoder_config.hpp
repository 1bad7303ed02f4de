#pragma once
// Host-side configuration of one link encoder node: its id, the range of counts it may report,
// and the conversion of its counts to the joint (link) angle. Validated once at start-up.
#include <cstdint>
#include <numbers>

#include "fj/config_status.hpp"
#include "fj/math/as_real.hpp"

namespace fj::protocol::link {

// Link encoders use node ids 0x20..0x3E in the node_id << 5 | cmd_id layout. Drives must use
// node ids 0x00..0x1F (docs/can/protocol.md, "Identifier plan"), so no link encoder id can ever
// equal an id of a drive's CANSimple message, whatever command the drive's firmware adds.
// 0x3F is left out: later ODrive firmware uses it as a broadcast node id.
inline constexpr std::uint8_t kFirstNodeId = 0x20;
inline constexpr std::uint8_t kLastNodeId = 0x3E;

// Velocity on the wire: int16, 0.001 rad/s per LSB (range +-32.767 rad/s, far above any link
// speed of the arm). INT16_MIN is reserved: "velocity not representable" (out of range).
inline constexpr int kVelocityRawPerRad_s = 1000;  // 1 LSB = 0.001 rad/s
inline constexpr std::int16_t kVelocityInvalidRaw = -32768;
inline constexpr std::int16_t kVelocityMaxRaw = 32767;

struct LinkEncoderConfig {
  std::uint8_t node_id = kFirstNodeId;
  std::uint32_t counts_per_rev = 16384;      // e.g. a 14-bit absolute magnetic encoder
  std::int32_t min_position_counts = 0;      // accepted range of the position field, inclusive:
  std::int32_t max_position_counts = 16383;  // a single-turn encoder reports 0 .. cpr - 1
  std::int32_t zero_offset_counts = 0;       // counts at link angle 0
  bool inverted = false;                     // true: the counts grow while the link angle decreases

  constexpr ConfigStatus validate() const {
    if (node_id < kFirstNodeId || node_id > kLastNodeId)
      return {ConfigError::kOutOfRange, "link_encoder.node_id"};
    if (counts_per_rev == 0) return {ConfigError::kNotPositive, "link_encoder.counts_per_rev"};
    if (min_position_counts > max_position_counts)
      return {ConfigError::kOutOfRange, "link_encoder.min_position_counts"};
    return {};
  }

  constexpr bool position_in_range(std::int32_t counts) const {
    return counts >= min_position_counts && counts <= max_position_counts;
  }

  // A single-turn encoder: its accepted range is exactly one revolution, so a reading that jumps
  // by more than half a turn has crossed the wrap (JointFeedback unwraps it).
  constexpr bool single_turn() const {
    return static_cast<std::int64_t>(max_position_counts) - min_position_counts + 1 ==
           static_cast<std::int64_t>(counts_per_rev);
  }

  // Link angle [rad] of a position reading (or of an unwrapped count, which may leave int32).
  template <class T>
  constexpr T position_rad(std::int64_t counts) const {
    const auto from_zero = static_cast<std::int64_t>(counts) - zero_offset_counts;
    const T rad =
        as_real<T>(from_zero) * (T(2) * std::numbers::pi_v<T>) / static_cast<T>(counts_per_rev);
    return inverted ? -rad : rad;
  }

  // Link velocity [rad/s] of a wire value; the node reports it in its own counting direction.
  // Precondition: raw != kVelocityInvalidRaw (the decoder rejects that value).
  template <class T>
  constexpr T velocity_rad_s(std::int16_t raw) const {
    // Division by the exact integer scale: the result is the correctly rounded raw / 1000.
    const T v = static_cast<T>(raw) / static_cast<T>(kVelocityRawPerRad_s);
    return inverted ? -v : v;
  }
};

}  // namespace fj::protocol::link
