#pragma once
// The boot table of one CANopen drive: what the master checks (identity 0x1018) and writes by
// SDO (CiA 301) before it starts the node, in order. Plain data, constexpr, no heap: a target
// image holds it as a constant, fj-controller loads it from a file, and default_boot_table()
// is flexjoint's fixed mapping (fj/protocol/cia402.hpp) as a table.
//
// Contract of a table, checked by validate():
//   - node_id 1..127; n_writes <= MaxWrites;
//   - every entry: size_bytes 1, 2 or 4 (an expedited SDO download; the value's bits above
//     8 * size_bytes are 0), index != 0, and not the identity object 0x1018 (read-only).
// The master writes writes[0 .. n_writes) in order, reads each one back and compares it with
// `value` (a mismatch is a fault naming the object). A zero field of `identity` is not
// compared (as a DCF with no vendor id / product code / revision does not constrain it).
#include <array>
#include <cstddef>
#include <cstdint>

#include "fj/config_status.hpp"

namespace fj::protocol::canopen {

struct SdoWriteEntry {
  std::uint16_t index;
  std::uint8_t subindex;
  std::uint8_t size_bytes;  // 1, 2 or 4
  std::uint32_t value;
  friend constexpr bool operator==(const SdoWriteEntry&, const SdoWriteEntry&) = default;
};

// 0x1018 sub 1, 2, 3.
struct DriveIdentity {
  std::uint32_t vendor_id;
  std::uint32_t product_code;
  std::uint32_t revision;
  friend constexpr bool operator==(const DriveIdentity&, const DriveIdentity&) = default;
};

template <std::size_t MaxWrites>
struct BootTable {
  static constexpr std::size_t kMaxWrites = MaxWrites;
  std::uint8_t node_id;
  DriveIdentity identity;
  std::array<SdoWriteEntry, MaxWrites> writes;
  std::size_t n_writes;

  // Appends an entry; false (and the table unchanged) when full.
  constexpr bool push(SdoWriteEntry e) {
    if (n_writes >= MaxWrites) return false;
    writes[n_writes++] = e;
    return true;
  }

  constexpr ConfigStatus validate() const {
    if (node_id < 1 || node_id > 127) return {ConfigError::kOutOfRange, "boot_table.node_id (1..127)"};
    if (n_writes > MaxWrites) return {ConfigError::kOutOfRange, "boot_table.n_writes"};
    for (std::size_t i = 0; i < n_writes; ++i) {
      const SdoWriteEntry& e = writes[i];
      if (e.size_bytes != 1 && e.size_bytes != 2 && e.size_bytes != 4)
        return {ConfigError::kOutOfRange, "boot_table.writes.size_bytes (1, 2 or 4)"};
      if (e.size_bytes < 4 && (e.value >> (8u * e.size_bytes)) != 0)
        return {ConfigError::kOutOfRange, "boot_table.writes.value (wider than size_bytes)"};
      if (e.index == 0 || e.index == 0x1018)
        return {ConfigError::kOutOfRange, "boot_table.writes.index (0 or 0x1018)"};
    }
    return {};
  }
};

// ---- object indices and values the default table uses (CiA 301 / CiA 402) --------------------

inline constexpr std::uint16_t kIndexIdentity = 0x1018;      // sub 1 vendor, 2 product, 3 revision
inline constexpr std::uint16_t kIndexHeartbeatProducer = 0x1017;  // u16, ms
inline constexpr std::uint16_t kIndexRpdoCommBase = 0x1400;  // + k for RPDO k+1
inline constexpr std::uint16_t kIndexRpdoMapBase = 0x1600;
inline constexpr std::uint16_t kIndexTpdoCommBase = 0x1800;
inline constexpr std::uint16_t kIndexTpdoMapBase = 0x1A00;
inline constexpr std::uint16_t kIndexModesOfOperation = 0x6060;  // i8
inline constexpr std::uint16_t kIndexRatedTorque = 0x6076;       // u32, mN m

// PDO communication parameter sub-indices (CiA 301): 1 COB-ID (bit 31 = PDO not valid),
// 2 transmission type, 5 event timer (for an RPDO, its deadline-monitoring timeout, ms).
inline constexpr std::uint8_t kPdoSubCobId = 1;
inline constexpr std::uint8_t kPdoSubTransmissionType = 2;
inline constexpr std::uint8_t kPdoSubEventTimer = 5;
inline constexpr std::uint32_t kPdoCobIdInvalid = 0x8000'0000u;
inline constexpr std::uint8_t kTransmissionSynchronous = 1;  // every SYNC
inline constexpr std::int8_t kModeCyclicSynchronousTorque = 10;

// A mapping entry: index << 16 | sub << 8 | length in bits.
constexpr std::uint32_t pdo_mapping(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  return static_cast<std::uint32_t>(index) << 16 | static_cast<std::uint32_t>(sub) << 8 | bits;
}

// What default_boot_table() needs beyond the node and identity; the defaults are the values
// docs/drives.md asked users to set once with the vendor's tool.
struct DefaultBootOptions {
  std::uint32_t rated_torque_mNm = 1000;  // 0x6076, motor side
  std::uint16_t heartbeat_ms = 100;       // 0x1017
  std::uint16_t rpdo_timeout_ms = 0;      // 0x1400 sub 5; 0: not written (no RPDO timeout)
};

// 1 mode + 3 used PDOs x 7 + RPDO timeout + 5 unused PDOs disabled + heartbeat + rated torque.
inline constexpr std::size_t kDefaultBootWrites = 1 + 3 * 7 + 5 + 1 + 1 + 1;
using DefaultBootTable = BootTable<kDefaultBootWrites>;

namespace detail {
// CiA 301 order for (re)mapping a PDO: make it invalid (COB-ID bit 31), set its transmission
// type (and event timer, if nonzero), clear the mapping count (sub 0 = 0), write the entries,
// set the count, make it valid.
template <std::size_t M, std::size_t E>
constexpr void push_pdo(BootTable<M>& t, std::uint16_t comm, std::uint16_t map,
                        std::uint32_t cob_id, const std::array<std::uint32_t, E>& entries,
                        std::uint16_t event_timer_ms = 0) {
  t.push({comm, kPdoSubCobId, 4, kPdoCobIdInvalid | cob_id});
  t.push({comm, kPdoSubTransmissionType, 1, kTransmissionSynchronous});
  if (event_timer_ms != 0) t.push({comm, kPdoSubEventTimer, 2, event_timer_ms});
  t.push({map, 0, 1, 0});
  for (std::size_t i = 0; i < E; ++i)
    t.push({map, static_cast<std::uint8_t>(i + 1), 4, entries[i]});
  t.push({map, 0, 1, static_cast<std::uint32_t>(E)});
  t.push({comm, kPdoSubCobId, 4, cob_id});
}
}  // namespace detail

// flexjoint's fixed mapping for node `node_id` (fj/protocol/cia402.hpp), in this order:
//   0x6060 = 10 (cyclic synchronous torque);
//   RPDO1 0x200+n: 0x1400/0x1600 -> controlword 0x6040 u16, target torque 0x6071 i16, sync,
//     and 0x1400 sub 5 = the RPDO timeout [ms] (written while the PDO is invalid) if
//     options.rpdo_timeout_ms is nonzero;
//   TPDO1 0x180+n: 0x1800/0x1A00 -> statusword 0x6041 u16, torque actual 0x6077 i16, sync;
//   TPDO2 0x280+n: 0x1801/0x1A01 -> position actual 0x6064 i32, velocity actual 0x606C i32;
//   RPDO2..4 (0x1401..0x1403) and TPDO3..4 (0x1802, 0x1803) invalid (bit 31 on their
//   pre-defined COB-IDs), so a factory-default drive sends and reads nothing else;
//   0x1017 heartbeat producer [ms]; 0x6076 rated torque [mN m].
constexpr DefaultBootTable default_boot_table(std::uint8_t node_id, const DriveIdentity& identity,
                                              const DefaultBootOptions& options = {}) {
  DefaultBootTable t{node_id, identity, {}, 0};
  const std::uint32_t n = node_id & 0x7Fu;
  t.push({kIndexModesOfOperation, 0, 1,
          static_cast<std::uint8_t>(kModeCyclicSynchronousTorque)});
  detail::push_pdo(t, kIndexRpdoCommBase, kIndexRpdoMapBase, 0x200u + n,
                   std::array<std::uint32_t, 2>{pdo_mapping(0x6040, 0, 16), pdo_mapping(0x6071, 0, 16)},
                   options.rpdo_timeout_ms);
  detail::push_pdo(t, kIndexTpdoCommBase, kIndexTpdoMapBase, 0x180u + n,
                   std::array<std::uint32_t, 2>{pdo_mapping(0x6041, 0, 16), pdo_mapping(0x6077, 0, 16)});
  detail::push_pdo(t, kIndexTpdoCommBase + 1, kIndexTpdoMapBase + 1, 0x280u + n,
                   std::array<std::uint32_t, 2>{pdo_mapping(0x6064, 0, 32), pdo_mapping(0x606C, 0, 32)});
  t.push({kIndexRpdoCommBase + 1, kPdoSubCobId, 4, kPdoCobIdInvalid | (0x300u + n)});
  t.push({kIndexRpdoCommBase + 2, kPdoSubCobId, 4, kPdoCobIdInvalid | (0x400u + n)});
  t.push({kIndexRpdoCommBase + 3, kPdoSubCobId, 4, kPdoCobIdInvalid | (0x500u + n)});
  t.push({kIndexTpdoCommBase + 2, kPdoSubCobId, 4, kPdoCobIdInvalid | (0x380u + n)});
  t.push({kIndexTpdoCommBase + 3, kPdoSubCobId, 4, kPdoCobIdInvalid | (0x480u + n)});
  t.push({kIndexHeartbeatProducer, 0, 2, options.heartbeat_ms});
  t.push({kIndexRatedTorque, 0, 4, options.rated_torque_mNm});
  return t;
}

}  // namespace fj::protocol::canopen
