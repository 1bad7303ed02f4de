#pragma once
// A CANopen (CiA 301) object dictionary for a simulated drive: the description of each entry
// (index, sub-index, data type, access, PDO mapping, default, limits, as an EDS gives them,
// CiA 306) in a table the caller keeps alive, and the current values in a fixed array. No heap,
// no exceptions: host and MCU images alike. The EDS loader (fj/sim/eds.hpp, host only) builds
// such a table from a file; sim_cia402_od.hpp has the simulated drive's own table as constants.
//
// Values are held as raw little-endian bits in a uint32 (every type this dictionary admits is
// 1, 2 or 4 bytes), except VISIBLE_STRING entries, which are constant text (`text`).
#include <cstddef>
#include <cstdint>
#include <span>

#include "fj/config_status.hpp"

namespace fj::sim::canopen {

// CiA 301 data type indices (the EDS's DataType=).
enum class DataType : std::uint16_t {
  kBoolean = 0x0001,
  kInteger8 = 0x0002,
  kInteger16 = 0x0003,
  kInteger32 = 0x0004,
  kUnsigned8 = 0x0005,
  kUnsigned16 = 0x0006,
  kUnsigned32 = 0x0007,
  kVisibleString = 0x0009,
};

constexpr bool is_known_type(std::uint32_t raw) {
  return (raw >= 0x0001 && raw <= 0x0007) || raw == 0x0009;
}
// Bytes of a value; 0 for VISIBLE_STRING (its length is its text's).
constexpr std::uint8_t size_of(DataType t) {
  switch (t) {
    case DataType::kBoolean:
    case DataType::kInteger8:
    case DataType::kUnsigned8: return 1;
    case DataType::kInteger16:
    case DataType::kUnsigned16: return 2;
    case DataType::kInteger32:
    case DataType::kUnsigned32: return 4;
    case DataType::kVisibleString: return 0;
  }
  return 0;
}
constexpr bool is_signed(DataType t) {
  return t == DataType::kInteger8 || t == DataType::kInteger16 || t == DataType::kInteger32;
}
constexpr const char* describe(DataType t) {
  switch (t) {
    case DataType::kBoolean: return "BOOLEAN";
    case DataType::kInteger8: return "INTEGER8";
    case DataType::kInteger16: return "INTEGER16";
    case DataType::kInteger32: return "INTEGER32";
    case DataType::kUnsigned8: return "UNSIGNED8";
    case DataType::kUnsigned16: return "UNSIGNED16";
    case DataType::kUnsigned32: return "UNSIGNED32";
    case DataType::kVisibleString: return "VISIBLE_STRING";
  }
  return "?";
}

// The EDS's AccessType= (CiA 306): ro, wo, rw, rwr, rww, const. rwr / rww (read-write, mapped
// to a TPDO / RPDO) behave as rw over SDO.
enum class Access : std::uint8_t { kRo, kWo, kRw, kRwr, kRww, kConst };
constexpr bool readable(Access a) { return a != Access::kWo; }
constexpr bool writable(Access a) { return a != Access::kRo && a != Access::kConst; }
constexpr const char* describe(Access a) {
  switch (a) {
    case Access::kRo: return "ro";
    case Access::kWo: return "wo";
    case Access::kRw: return "rw";
    case Access::kRwr: return "rwr";
    case Access::kRww: return "rww";
    case Access::kConst: return "const";
  }
  return "?";
}

struct ObjectEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  DataType type = DataType::kUnsigned8;
  Access access = Access::kRo;
  bool pdo_mappable = false;
  std::uint32_t default_value = 0;    // raw bits (a signed default in two's complement)
  bool default_plus_node_id = false;  // DefaultValue=$NODEID+...: the node id is added
  bool has_low = false;
  bool has_high = false;
  std::int64_t low = 0;  // LowLimit / HighLimit, as numbers of the entry's type
  std::int64_t high = 0;
  const char* name = "";        // ParameterName
  const char* text = nullptr;   // VISIBLE_STRING: the constant text
};

// ---- SDO abort codes (CiA 301, table 22): the ones this server sends --------------------------
enum class SdoAbort : std::uint32_t {
  kToggleNotAlternated = 0x0503'0000,
  kTimeout = 0x0504'0000,
  kInvalidCommand = 0x0504'0001,
  kUnsupportedAccess = 0x0601'0000,
  kWriteOnly = 0x0601'0001,
  kReadOnly = 0x0601'0002,
  kNoObject = 0x0602'0000,
  kNotMappable = 0x0604'0041,
  kMappingTooLong = 0x0604'0042,
  kIncompatible = 0x0604'0043,
  kLengthMismatch = 0x0607'0010,
  kNoSubindex = 0x0609'0011,
  kInvalidValue = 0x0609'0030,
  kValueTooHigh = 0x0609'0031,
  kValueTooLow = 0x0609'0032,
  kGeneral = 0x0800'0000,
  kDeviceState = 0x0800'0022,
};

constexpr const char* describe(SdoAbort a) {
  switch (a) {
    case SdoAbort::kToggleNotAlternated: return "toggle bit not alternated";
    case SdoAbort::kTimeout: return "SDO protocol timed out";
    case SdoAbort::kInvalidCommand: return "client/server command specifier not valid or unknown";
    case SdoAbort::kUnsupportedAccess: return "unsupported access to an object";
    case SdoAbort::kWriteOnly: return "attempt to read a write only object";
    case SdoAbort::kReadOnly: return "attempt to write a read only object";
    case SdoAbort::kNoObject: return "object does not exist in the object dictionary";
    case SdoAbort::kNotMappable: return "object cannot be mapped to the PDO";
    case SdoAbort::kMappingTooLong: return "number and length of mapped objects exceed PDO length";
    case SdoAbort::kIncompatible: return "general parameter incompatibility";
    case SdoAbort::kLengthMismatch: return "data type does not match, length of service parameter does not match";
    case SdoAbort::kNoSubindex: return "sub-index does not exist";
    case SdoAbort::kInvalidValue: return "invalid value for parameter";
    case SdoAbort::kValueTooHigh: return "value of parameter written too high";
    case SdoAbort::kValueTooLow: return "value of parameter written too low";
    case SdoAbort::kGeneral: return "general error";
    case SdoAbort::kDeviceState: return "data cannot be transferred because of the present device state";
  }
  return "unknown abort code";
}

// The value of `raw` (the low size_of(t) bytes) as a number of type t: sign-extended for the
// INTEGER types.
constexpr std::int64_t as_number(DataType t, std::uint32_t raw) {
  switch (t) {
    case DataType::kInteger8: return static_cast<std::int8_t>(raw & 0xFFu);
    case DataType::kInteger16: return static_cast<std::int16_t>(raw & 0xFFFFu);
    case DataType::kInteger32: return static_cast<std::int32_t>(raw);
    case DataType::kBoolean:
    case DataType::kUnsigned8: return raw & 0xFFu;
    case DataType::kUnsigned16: return raw & 0xFFFFu;
    default: return raw;
  }
}

// Whether a written value is acceptable for entry e: BOOLEAN 0 or 1, then the limits.
// 0 when it is, else the abort code (value too high / too low / invalid).
constexpr std::uint32_t range_abort(const ObjectEntry& e, std::uint32_t raw) {
  const std::int64_t v = as_number(e.type, raw);
  if (e.type == DataType::kBoolean && v > 1) return static_cast<std::uint32_t>(SdoAbort::kValueTooHigh);
  if (e.has_high && v > e.high) return static_cast<std::uint32_t>(SdoAbort::kValueTooHigh);
  if (e.has_low && v < e.low) return static_cast<std::uint32_t>(SdoAbort::kValueTooLow);
  return 0;
}

// Capacity of one drive's dictionary (entries, sub-indices counted one by one).
inline constexpr std::size_t kMaxObjectEntries = 96;

// The current values of a table's entries. The table (`entries`) is kept by the caller.
class ObjectDictionary {
 public:
  ObjectDictionary() = default;

  // Takes `entries` and sets every value to its default for node `node_id`. Refused (and the
  // dictionary left empty) when the table is larger than kMaxObjectEntries or an entry has an
  // unknown type or a default outside its own limits.
  ConfigStatus init(std::span<const ObjectEntry> entries, std::uint8_t node_id) {
    entries_ = {};
    if (entries.size() > kMaxObjectEntries)
      return {ConfigError::kOutOfRange, "object_dictionary (more entries than kMaxObjectEntries)"};
    for (const ObjectEntry& e : entries) {
      if (!is_known_type(static_cast<std::uint32_t>(e.type)))
        return {ConfigError::kOutOfRange, "object_dictionary.type"};
      if (e.type != DataType::kVisibleString && range_abort(e, default_of(e, node_id)) != 0)
        return {ConfigError::kOutOfRange, "object_dictionary.default_value (outside its limits)"};
    }
    entries_ = entries;
    reset(node_id);
    return {};
  }

  // Every value back to its default (a reboot without stored parameters).
  void reset(std::uint8_t node_id) {
    for (std::size_t i = 0; i < entries_.size(); ++i) values_[i] = default_of(entries_[i], node_id);
  }

  static constexpr std::uint32_t default_of(const ObjectEntry& e, std::uint8_t node_id) {
    return e.default_plus_node_id ? e.default_value + node_id : e.default_value;
  }

  // Position of (index, sub) in the table; -1 if absent.
  int find(std::uint16_t index, std::uint8_t sub) const {
    for (std::size_t i = 0; i < entries_.size(); ++i)
      if (entries_[i].index == index && entries_[i].subindex == sub) return static_cast<int>(i);
    return -1;
  }
  bool has_index(std::uint16_t index) const {
    for (const ObjectEntry& e : entries_)
      if (e.index == index) return true;
    return false;
  }
  // The abort for an absent (index, sub): no object, or no sub-index of an existing object.
  std::uint32_t absent_abort(std::uint16_t index) const {
    return static_cast<std::uint32_t>(has_index(index) ? SdoAbort::kNoSubindex : SdoAbort::kNoObject);
  }

  std::size_t size() const { return entries_.size(); }
  const ObjectEntry& entry(int i) const { return entries_[static_cast<std::size_t>(i)]; }
  std::uint32_t value(int i) const { return values_[static_cast<std::size_t>(i)]; }
  void set(int i, std::uint32_t raw) { values_[static_cast<std::size_t>(i)] = raw; }

  // Convenience: the value of (index, sub), or `otherwise` if absent.
  std::uint32_t get(std::uint16_t index, std::uint8_t sub, std::uint32_t otherwise = 0) const {
    const int i = find(index, sub);
    return i < 0 ? otherwise : value(i);
  }
  // Sets (index, sub) if present; false if absent.
  bool put(std::uint16_t index, std::uint8_t sub, std::uint32_t raw) {
    const int i = find(index, sub);
    if (i < 0) return false;
    set(i, raw);
    return true;
  }

 private:
  std::span<const ObjectEntry> entries_{};
  std::uint32_t values_[kMaxObjectEntries] = {};
};

}  // namespace fj::sim::canopen
