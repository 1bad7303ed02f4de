#pragma once
// A classic CAN 2.0 frame as the HAL hands it over: value type, no heap, trivially copyable.
#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "fj/hal/tick.hpp"

namespace fj::hal {

inline constexpr std::uint32_t kMaxStandardId = 0x7FF;        // 11-bit identifier
inline constexpr std::uint32_t kMaxExtendedId = 0x1FFF'FFFF;  // 29-bit identifier
inline constexpr std::uint8_t kMaxClassicDlc = 8;             // classic CAN: at most 8 bytes

// Bits of CanFrame::flags. The same meaning as SocketCAN's EFF/RTR/ERR id flags, kept in a
// separate field so `id` is always the bare identifier.
inline constexpr std::uint8_t kCanFlagExtended = 0x01;  // 29-bit id (IDE set)
inline constexpr std::uint8_t kCanFlagRtr = 0x02;       // remote transmission request
inline constexpr std::uint8_t kCanFlagError = 0x04;     // error frame reported by the controller
inline constexpr std::uint8_t kCanFlagMask = kCanFlagExtended | kCanFlagRtr | kCanFlagError;

struct CanFrame {
  std::uint32_t id = 0;    // 11-bit (standard) or 29-bit (kCanFlagExtended) identifier
  std::uint8_t flags = 0;  // kCanFlag* bits
  std::uint8_t dlc =
      0;  // payload length 0..8; a backend may report a raw DLC > 8 (decoders reject it)
  std::array<std::uint8_t, 8> data{};  // bytes at index >= dlc carry no meaning
  Tick timestamp_ticks = 0;  // receive time (clock.hpp ticks) for received frames; 0 when sending

  constexpr bool is_extended() const { return (flags & kCanFlagExtended) != 0; }
  constexpr bool is_rtr() const { return (flags & kCanFlagRtr) != 0; }
  constexpr bool is_error() const { return (flags & kCanFlagError) != 0; }

  friend constexpr bool operator==(const CanFrame&, const CanFrame&) = default;
};

static_assert(std::is_trivially_copyable_v<CanFrame>, "frames are copied through ISR queues");

// A frame a classic CAN controller could put on the wire: id fits its format, dlc <= 8, no
// unknown flag bits.
constexpr bool is_well_formed(const CanFrame& f) {
  if ((f.flags & ~kCanFlagMask) != 0) return false;
  if (f.dlc > kMaxClassicDlc) return false;
  return f.id <= (f.is_extended() ? kMaxExtendedId : kMaxStandardId);
}

// Equal as seen on the wire: id, flags, dlc and the first dlc bytes. Ignores the timestamp and
// the meaningless bytes past dlc. Frames with dlc > 8 compare only their first 8 bytes.
constexpr bool same_on_wire(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.flags != b.flags || a.dlc != b.dlc) return false;
  const std::size_t n = a.dlc < kMaxClassicDlc ? a.dlc : kMaxClassicDlc;
  for (std::size_t i = 0; i < n; ++i)
    if (a.data[i] != b.data[i]) return false;
  return true;
}

}  // namespace fj::hal
