#pragma once
// CANopen (CiA 301) messages and the CiA 402 drive profile, the subset a host that commands
// torque to N servo drives uses. Pure functions, header-only, constexpr, no heap: encoders
// build a frame, decoders validate one and never expose a rejected value (Decoded<T>). Classic
// CAN, 11-bit COB-IDs, every multi-byte value little-endian, DLCs exact.
//
// flexjoint's FIXED PDO mapping (the drives are configured to it; no SDO traffic at run time):
//   RPDO1 0x200+node, DLC 4: controlword 0x6040 u16 (bytes 0-1), target torque 0x6071 i16
//         (bytes 2-3, thousandths of rated torque 0x6076). Synchronous: applied at the next SYNC.
//   TPDO1 0x180+node, DLC 4: statusword 0x6041 u16 (bytes 0-1), torque actual 0x6077 i16
//         (bytes 2-3, thousandths of rated torque). Sent by the drive after each SYNC.
//   TPDO2 0x280+node, DLC 8: position actual 0x6064 i32 [counts] (bytes 0-3), velocity actual
//         0x606C i32 [counts/s] (bytes 4-7). Sent after each SYNC. The drives' position and
//         velocity factors are 1, so these objects carry encoder increments.
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <optional>

#include "fj/config_status.hpp"
#include "fj/hal/can_frame.hpp"
#include "fj/protocol/byte_order.hpp"
#include "fj/protocol/reject_reason.hpp"

namespace fj::protocol::cia402 {

// ---- COB-IDs ---------------------------------------------------------------------------------

inline constexpr std::uint8_t kMinNodeId = 1;
inline constexpr std::uint8_t kMaxNodeId = 127;
inline constexpr std::uint32_t kNodeMask = 0x7F;

inline constexpr std::uint32_t kCobIdNmt = 0x000;
inline constexpr std::uint32_t kCobIdSync = 0x080;
inline constexpr std::uint32_t kCobIdEmcyBase = 0x080;
inline constexpr std::uint32_t kCobIdTpdo1Base = 0x180;
inline constexpr std::uint32_t kCobIdTpdo2Base = 0x280;
inline constexpr std::uint32_t kCobIdRpdo1Base = 0x200;
inline constexpr std::uint32_t kCobIdHeartbeatBase = 0x700;

constexpr bool is_valid_node(std::uint8_t node) {
  return node >= kMinNodeId && node <= kMaxNodeId;
}

// Precondition: is_valid_node(node); base is a function's COB-ID with node 0 (e.g. 0x380 for
// TPDO3). The node is masked to 7 bits so the result keeps its function code and is an 11-bit id;
// node 0 is out of contract (EMCY of node 0 would be the SYNC id), and decoders reject every
// function id with node 0.
constexpr std::uint32_t cob_id(std::uint32_t base, std::uint8_t node) {
  return base | (node & kNodeMask);
}
constexpr std::uint32_t cob_id_emcy(std::uint8_t node) {
  return cob_id(kCobIdEmcyBase, node);
}
constexpr std::uint32_t cob_id_tpdo1(std::uint8_t node) {
  return cob_id(kCobIdTpdo1Base, node);
}
constexpr std::uint32_t cob_id_tpdo2(std::uint8_t node) {
  return cob_id(kCobIdTpdo2Base, node);
}
constexpr std::uint32_t cob_id_rpdo1(std::uint8_t node) {
  return cob_id(kCobIdRpdo1Base, node);
}
constexpr std::uint32_t cob_id_heartbeat(std::uint8_t node) {
  return cob_id(kCobIdHeartbeatBase, node);
}

// The functions this codec handles. Everything else (TPDO3/4, RPDO2..4, SDO, LSS, a function
// id with node 0, ids wider than 11 bits) is kOther.
enum class Function { kNmt, kSync, kEmcy, kTpdo1, kTpdo2, kRpdo1, kHeartbeat, kOther };

struct CobId {
  Function function = Function::kOther;
  std::uint8_t node = 0;  // 1..127 for node-addressed functions; 0 for kNmt, kSync, kOther
  friend constexpr bool operator==(const CobId&, const CobId&) = default;
};

constexpr CobId classify(std::uint32_t id) {
  if (id > hal::kMaxStandardId) return {};
  if (id == kCobIdNmt) return {Function::kNmt, 0};
  if (id == kCobIdSync) return {Function::kSync, 0};
  const auto node = static_cast<std::uint8_t>(id & kNodeMask);
  const std::uint32_t base = id & ~kNodeMask;
  if (!is_valid_node(node)) return {};
  if (base == kCobIdEmcyBase) return {Function::kEmcy, node};
  if (base == kCobIdTpdo1Base) return {Function::kTpdo1, node};
  if (base == kCobIdTpdo2Base) return {Function::kTpdo2, node};
  if (base == kCobIdRpdo1Base) return {Function::kRpdo1, node};
  if (base == kCobIdHeartbeatBase) return {Function::kHeartbeat, node};
  return {};
}

// ---- exact DLCs --------------------------------------------------------------------------------

inline constexpr std::uint8_t kNmtDlc = 2;
inline constexpr std::uint8_t kSyncDlc = 0;             // without a counter
inline constexpr std::uint8_t kSyncWithCounterDlc = 1;  // with a counter 1..kMaxSyncCounter
inline constexpr std::uint8_t kMaxSyncCounter = 240;
inline constexpr std::uint8_t kEmcyDlc = 8;
inline constexpr std::uint8_t kHeartbeatDlc = 1;
inline constexpr std::uint8_t kRxPdo1Dlc = 4;
inline constexpr std::uint8_t kTxPdo1Dlc = 4;
inline constexpr std::uint8_t kTxPdo2Dlc = 8;

// ---- message types -------------------------------------------------------------------------

enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

constexpr bool is_nmt_command(std::uint8_t raw) {
  return raw == 0x01 || raw == 0x02 || raw == 0x80 || raw == 0x81 || raw == 0x82;
}

// The NMT state a heartbeat reports (bit 7, node guarding's toggle bit, is 0 in a heartbeat).
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

constexpr bool is_nmt_state(std::uint8_t raw) {
  return raw == 0x00 || raw == 0x04 || raw == 0x05 || raw == 0x7F;
}

// NMT 0x000, DLC 2: command (byte 0), addressed node (byte 1; 0 = all nodes).
struct Nmt {
  NmtCommand command = NmtCommand::kStart;
  std::uint8_t node = 0;
  friend constexpr bool operator==(const Nmt&, const Nmt&) = default;
};

// SYNC 0x080. counter 0: no counter (DLC 0); 1..240: the counter (DLC 1).
struct Sync {
  std::uint8_t counter = 0;
  friend constexpr bool operator==(const Sync&, const Sync&) = default;
};

// EMCY 0x080+node, DLC 8: error code u16 (bytes 0-1), error register 0x1001 u8 (byte 2),
// manufacturer-specific bytes 3-7 (kept raw).
struct Emcy {
  std::uint16_t error_code = 0;
  std::uint8_t error_register = 0;
  std::array<std::uint8_t, 5> manufacturer{};
  // Error code 0x0000: the drive reports "error reset / no error".
  constexpr bool is_error_reset() const { return error_code == 0; }
  friend constexpr bool operator==(const Emcy&, const Emcy&) = default;
};

struct RxPdo1 {
  std::uint16_t controlword = 0;
  std::int16_t target_torque_permille = 0;  // thousandths of rated torque
  friend constexpr bool operator==(const RxPdo1&, const RxPdo1&) = default;
};

struct TxPdo1 {
  std::uint16_t statusword = 0;
  std::int16_t torque_actual_permille = 0;  // thousandths of rated torque
  friend constexpr bool operator==(const TxPdo1&, const TxPdo1&) = default;
};

struct TxPdo2 {
  std::int32_t position_counts = 0;    // encoder increments
  std::int32_t velocity_counts_s = 0;  // encoder increments per second
  friend constexpr bool operator==(const TxPdo2&, const TxPdo2&) = default;
};

namespace detail {
constexpr hal::CanFrame make_frame(std::uint32_t id, std::uint8_t dlc) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  return f;
}
constexpr bool function_is(const hal::CanFrame& f, Function fn) {
  return classify(f.id).function == fn;
}
}  // namespace detail

// ---- encoders ------------------------------------------------------------------------------

// Precondition: node <= kMaxNodeId. The node byte is written unmasked: masking would turn an
// out-of-contract 128 into 0, "all nodes"; the decoder rejects it instead.
constexpr hal::CanFrame encode_nmt(NmtCommand command, std::uint8_t node) {
  hal::CanFrame f = detail::make_frame(kCobIdNmt, kNmtDlc);
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node;
  return f;
}

// Empty when the counter exceeds kMaxSyncCounter.
constexpr std::optional<hal::CanFrame> encode_sync(Sync s = {}) {
  if (s.counter > kMaxSyncCounter) return std::nullopt;
  if (s.counter == 0) return detail::make_frame(kCobIdSync, kSyncDlc);
  hal::CanFrame f = detail::make_frame(kCobIdSync, kSyncWithCounterDlc);
  f.data[0] = s.counter;
  return f;
}

constexpr hal::CanFrame encode_emcy(std::uint8_t node, const Emcy& e) {
  hal::CanFrame f = detail::make_frame(cob_id_emcy(node), kEmcyDlc);
  put_u16_le<0>(f.data, e.error_code);
  f.data[2] = e.error_register;
  for (std::size_t i = 0; i < e.manufacturer.size(); ++i) f.data[3 + i] = e.manufacturer[i];
  return f;
}

// NmtState::kBootUp makes the boot-up message.
constexpr hal::CanFrame encode_heartbeat(std::uint8_t node, NmtState state) {
  hal::CanFrame f = detail::make_frame(cob_id_heartbeat(node), kHeartbeatDlc);
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

constexpr hal::CanFrame encode_rpdo1(std::uint8_t node, const RxPdo1& p) {
  hal::CanFrame f = detail::make_frame(cob_id_rpdo1(node), kRxPdo1Dlc);
  put_u16_le<0>(f.data, p.controlword);
  put_i16_le<2>(f.data, p.target_torque_permille);
  return f;
}

constexpr hal::CanFrame encode_tpdo1(std::uint8_t node, const TxPdo1& p) {
  hal::CanFrame f = detail::make_frame(cob_id_tpdo1(node), kTxPdo1Dlc);
  put_u16_le<0>(f.data, p.statusword);
  put_i16_le<2>(f.data, p.torque_actual_permille);
  return f;
}

constexpr hal::CanFrame encode_tpdo2(std::uint8_t node, const TxPdo2& p) {
  hal::CanFrame f = detail::make_frame(cob_id_tpdo2(node), kTxPdo2Dlc);
  put_i32_le<0>(f.data, p.position_counts);
  put_i32_le<4>(f.data, p.velocity_counts_s);
  return f;
}

// ---- decoders (node-addressed: the node is the caller's business, the function must match
// and the node must be 1..127) ------------------------------------------------------------------

// Unknown command or a node byte above 127: kOutOfRange.
constexpr Decoded<Nmt> decode_nmt(const hal::CanFrame& f) {
  RejectReason why{};
  if (!check_data_frame(f, f.id == kCobIdNmt, kNmtDlc, why)) return Decoded<Nmt>::reject(why);
  if (!is_nmt_command(f.data[0]) || f.data[1] > kMaxNodeId)
    return Decoded<Nmt>::reject(RejectReason::kOutOfRange);
  return Decoded<Nmt>::accept({static_cast<NmtCommand>(f.data[0]), f.data[1]});
}

// DLC 0 or 1; a counter of 0 or above 240: kOutOfRange.
constexpr Decoded<Sync> decode_sync(const hal::CanFrame& f) {
  RejectReason why{};
  const std::uint8_t dlc = f.dlc == kSyncWithCounterDlc ? kSyncWithCounterDlc : kSyncDlc;
  if (!check_data_frame(f, f.id == kCobIdSync, dlc, why)) return Decoded<Sync>::reject(why);
  if (dlc == kSyncDlc) return Decoded<Sync>::accept({});
  if (f.data[0] == 0 || f.data[0] > kMaxSyncCounter)
    return Decoded<Sync>::reject(RejectReason::kOutOfRange);
  return Decoded<Sync>::accept({f.data[0]});
}

constexpr Decoded<Emcy> decode_emcy(const hal::CanFrame& f) {
  RejectReason why{};
  if (!check_data_frame(f, detail::function_is(f, Function::kEmcy), kEmcyDlc, why))
    return Decoded<Emcy>::reject(why);
  Emcy e;
  e.error_code = get_u16_le<0>(f.data);
  e.error_register = f.data[2];
  for (std::size_t i = 0; i < e.manufacturer.size(); ++i) e.manufacturer[i] = f.data[3 + i];
  return Decoded<Emcy>::accept(e);
}

// A state byte other than the four NmtStates: kOutOfRange.
constexpr Decoded<NmtState> decode_heartbeat(const hal::CanFrame& f) {
  RejectReason why{};
  if (!check_data_frame(f, detail::function_is(f, Function::kHeartbeat), kHeartbeatDlc, why))
    return Decoded<NmtState>::reject(why);
  if (!is_nmt_state(f.data[0])) return Decoded<NmtState>::reject(RejectReason::kOutOfRange);
  return Decoded<NmtState>::accept(static_cast<NmtState>(f.data[0]));
}

constexpr Decoded<RxPdo1> decode_rpdo1(const hal::CanFrame& f) {
  RejectReason why{};
  if (!check_data_frame(f, detail::function_is(f, Function::kRpdo1), kRxPdo1Dlc, why))
    return Decoded<RxPdo1>::reject(why);
  return Decoded<RxPdo1>::accept({get_u16_le<0>(f.data), get_i16_le<2>(f.data)});
}

constexpr Decoded<TxPdo1> decode_tpdo1(const hal::CanFrame& f) {
  RejectReason why{};
  if (!check_data_frame(f, detail::function_is(f, Function::kTpdo1), kTxPdo1Dlc, why))
    return Decoded<TxPdo1>::reject(why);
  return Decoded<TxPdo1>::accept({get_u16_le<0>(f.data), get_i16_le<2>(f.data)});
}

constexpr Decoded<TxPdo2> decode_tpdo2(const hal::CanFrame& f) {
  RejectReason why{};
  if (!check_data_frame(f, detail::function_is(f, Function::kTpdo2), kTxPdo2Dlc, why))
    return Decoded<TxPdo2>::reject(why);
  return Decoded<TxPdo2>::accept({get_i32_le<0>(f.data), get_i32_le<4>(f.data)});
}

// ---- CiA 402 state machine: statusword -------------------------------------------------------

enum class State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,
};

// Statusword bits 0-3, 5, 6 (ready to switch on, switched on, operation enabled, fault, quick
// stop, switch on disabled); the other bits (voltage enabled, warning, remote, ...) are ignored.
constexpr State state_of(std::uint16_t statusword) {
  const unsigned a = statusword & 0x4Fu;
  const unsigned b = statusword & 0x6Fu;
  if (a == 0x00) return State::kNotReadyToSwitchOn;
  if (a == 0x40) return State::kSwitchOnDisabled;
  if (a == 0x0F) return State::kFaultReactionActive;
  if (a == 0x08) return State::kFault;
  if (b == 0x21) return State::kReadyToSwitchOn;
  if (b == 0x23) return State::kSwitchedOn;
  if (b == 0x27) return State::kOperationEnabled;
  if (b == 0x07) return State::kQuickStopActive;
  return State::kUnknown;
}

namespace detail {
struct StateInfo {
  std::uint16_t statusword;
  const char* name;
};
// Indexed by State.
inline constexpr StateInfo kStateInfo[] = {{0x0000, "not ready to switch on"},
                                           {0x0040, "switch on disabled"},
                                           {0x0021, "ready to switch on"},
                                           {0x0023, "switched on"},
                                           {0x0027, "operation enabled"},
                                           {0x0007, "quick stop active"},
                                           {0x000F, "fault reaction active"},
                                           {0x0008, "fault"},
                                           {0x004F, "unknown"}};
static_assert(std::size(kStateInfo) == static_cast<std::size_t>(State::kUnknown) + 1);
constexpr const StateInfo& info_of(State s) {
  const auto i = static_cast<std::size_t>(s);
  return kStateInfo[i < std::size(kStateInfo) ? i : std::size(kStateInfo) - 1];
}
}  // namespace detail

// The state bits only (a simulated drive ORs in the rest); state_of(statusword_of(s)) == s for
// every State, kUnknown included (0x004F matches no pattern).
constexpr std::uint16_t statusword_of(State s) {
  return detail::info_of(s).statusword;
}
constexpr const char* describe(State s) {
  return detail::info_of(s).name;
}

// ---- CiA 402 state machine: controlword ------------------------------------------------------

inline constexpr std::uint16_t kControlwordShutdown = 0x06;
inline constexpr std::uint16_t kControlwordSwitchOn = 0x07;
inline constexpr std::uint16_t kControlwordEnableOperation = 0x0F;
inline constexpr std::uint16_t kControlwordDisableVoltage = 0x00;
inline constexpr std::uint16_t kControlwordQuickStop = 0x02;
inline constexpr std::uint16_t kControlwordDisableOperation = 0x07;  // = switch on
inline constexpr std::uint16_t kControlwordFaultReset = 0x80;  // acts on the 0 -> 1 edge of bit 7

// The next command from `current` toward operation enabled (one transition per call; the host
// sends it until the statusword shows the next state). Fault: disable voltage, never the
// fault-reset edge: resetting is the caller's decision, and 0x00 clears bit 7 so a following
// kControlwordFaultReset is an edge. Not ready to switch on and fault reaction active advance
// on their own; quick stop active leaves through switch on disabled.
constexpr std::uint16_t controlword_toward_enabled(State current) {
  if (current == State::kSwitchOnDisabled) return kControlwordShutdown;
  if (current == State::kReadyToSwitchOn) return kControlwordSwitchOn;
  if (current == State::kSwitchedOn || current == State::kOperationEnabled)
    return kControlwordEnableOperation;
  return kControlwordDisableVoltage;
}

// The command a drive reads from a controlword (bits 0-3 and 7), for the simulated drive.
// Switch on and disable operation share the pattern 0x07: command_of returns kSwitchOn and the
// drive reads it by its state (from operation enabled it is disable operation, transition 5);
// kDisableOperation is never returned. Likewise 0x0F from ready to switch on may be taken as
// switch on + enable operation (transitions 3 + 4); that too is the drive's reading.
// kFaultReset: bit 7 rose (clear in previous_controlword, set now); it takes precedence over
// the other bits. kNone: bit 7 held set, no edge (every other pattern is a command).
enum class Command : std::uint8_t {
  kShutdown,
  kSwitchOn,
  kEnableOperation,
  kDisableVoltage,
  kQuickStop,
  kDisableOperation,
  kFaultReset,
  kNone,
};

constexpr Command command_of(std::uint16_t controlword, std::uint16_t previous_controlword) {
  if ((controlword & 0x80u) != 0 && (previous_controlword & 0x80u) == 0)
    return Command::kFaultReset;
  if ((controlword & 0x82u) == 0x00) return Command::kDisableVoltage;
  if ((controlword & 0x86u) == 0x02) return Command::kQuickStop;
  if ((controlword & 0x87u) == 0x06) return Command::kShutdown;
  if ((controlword & 0x8Fu) == 0x07) return Command::kSwitchOn;
  if ((controlword & 0x8Fu) == 0x0F) return Command::kEnableOperation;
  return Command::kNone;
}

// ---- scaling ---------------------------------------------------------------------------------

namespace detail {
constexpr bool is_nan_f64(double v) {
  const auto b = std::bit_cast<std::uint64_t>(v);
  return (b & 0x7FF0'0000'0000'0000u) == 0x7FF0'0000'0000'0000u &&
         (b & 0x000F'FFFF'FFFF'FFFFu) != 0;
}
// Round half away from zero, saturating to [lo, hi]; NaN -> 0. x - trunc(x) is exact in
// double, so the rounding has no x + 0.5 error.
constexpr std::int64_t round_saturate(double x, std::int64_t lo, std::int64_t hi) {
  if (is_nan_f64(x)) return 0;
  if (x >= static_cast<double>(hi)) return hi;
  if (x <= static_cast<double>(lo)) return lo;
  std::int64_t t = static_cast<std::int64_t>(x);  // |x| < 2^31 here: no overflow
  const double frac = x - static_cast<double>(t);
  if (frac >= 0.5) ++t;
  if (frac <= -0.5) --t;
  return t < lo ? lo : (t > hi ? hi : t);
}
// The same in float, for values a tick converts (|x| < 2^23 after saturation: frac is exact).
constexpr std::int32_t round_saturate_f32(float x, std::int32_t lo, std::int32_t hi) {
  if (!(x == x)) return 0;
  if (x >= static_cast<float>(hi)) return hi;
  if (x <= static_cast<float>(lo)) return lo;
  std::int32_t t = static_cast<std::int32_t>(x);
  const float frac = x - static_cast<float>(t);
  if (frac >= 0.5f) ++t;
  if (frac <= -0.5f) --t;
  return t < lo ? lo : (t > hi ? hi : t);
}
}  // namespace detail

inline constexpr std::int16_t kMaxTorquePermille = 32767;  // saturation is symmetric: +-32767

// Motor-side torque [N*m] <-> thousandths of the rated torque 0x6076 [mN*m]. 1 LSB =
// rated_torque_mNm / 1000 mN*m (e.g. 1.5 mN*m at a rated 1.5 N*m). Computed in float, the
// wire's own precision (a Cortex-M4F has no double unit, and this runs in the tick): the
// relative error of the product, a few 1e-8, is far below the 1 / 32767 of one LSB, so only
// values within that of a half LSB can round the other way.
struct TorqueScale {
  std::uint32_t rated_torque_mNm = 0;

  constexpr ConfigStatus validate() const {
    if (rated_torque_mNm == 0) return {ConfigError::kNotPositive, "cia402.rated_torque_mNm"};
    return {};
  }
  // Rounded to nearest (half away from zero), finite values beyond range saturate at
  // +-kMaxTorquePermille. Empty for a non-finite torque or an invalid scale: the loop counts
  // it as a send error, it never becomes a silent 0 on the wire.
  constexpr std::optional<std::int16_t> to_permille(float motor_Nm) const {
    if (!is_finite_f32(motor_Nm) || rated_torque_mNm == 0) return std::nullopt;
    const float permille = motor_Nm * (1.0e6f / static_cast<float>(rated_torque_mNm));
    return static_cast<std::int16_t>(
        detail::round_saturate_f32(permille, -kMaxTorquePermille, kMaxTorquePermille));
  }
  // Any int16 (-32768 included). Precondition: validate().ok() (else the result is 0).
  constexpr float to_Nm(std::int16_t permille) const {
    return static_cast<float>(permille) * (static_cast<float>(rated_torque_mNm) * 1.0e-6f);
  }
};

// Encoder increments <-> motor-side revolutions, in float: single counts stay distinguishable
// while |counts| < 2^23 (e.g. 64 rev at 2^17 counts/rev); beyond that the float's resolution
// governs, and callers that need exact multi-turn positions keep the raw TxPdo2 counts.
// Precondition of the conversions: validate().ok().
struct EncoderScale {
  std::uint32_t counts_per_rev = 0;

  constexpr ConfigStatus validate() const {
    if (counts_per_rev == 0) return {ConfigError::kNotPositive, "cia402.counts_per_rev"};
    return {};
  }
  // In float (the tick's precision on a Cortex-M4F): exact below 2^24 counts, within 2 ulp
  // beyond.
  constexpr float position_rev(std::int32_t counts) const {
    return static_cast<float>(counts) / static_cast<float>(counts_per_rev);
  }
  constexpr float velocity_rev_s(std::int32_t counts_s) const { return position_rev(counts_s); }
  // For the simulated drive: rounded to nearest, saturating at the int32 limits (a real drive's
  // counter wraps instead), NaN -> 0 (the plant's state is finite by contract).
  constexpr std::int32_t counts_of_rev(double rev) const {
    return static_cast<std::int32_t>(detail::round_saturate(
        rev * static_cast<double>(counts_per_rev), std::numeric_limits<std::int32_t>::min(),
        std::numeric_limits<std::int32_t>::max()));
  }
  constexpr std::int32_t counts_s_of_rev_s(double rev_s) const { return counts_of_rev(rev_s); }
};

}  // namespace fj::protocol::cia402
