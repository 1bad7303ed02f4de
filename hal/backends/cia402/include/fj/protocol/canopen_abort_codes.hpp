#pragma once
// SDO abort codes (CiA 301, table "SDO abort codes"), each with its standard name. constexpr,
// no heap: abort_code_name() returns a static string, "unknown abort code" for a value the
// standard does not define (manufacturer codes are not standard).
#include <cstddef>
#include <cstdint>
#include <iterator>

namespace fj::protocol::canopen {

namespace abort_code {
inline constexpr std::uint32_t kToggleBitNotAlternated = 0x0503'0000;
inline constexpr std::uint32_t kSdoProtocolTimedOut = 0x0504'0000;
inline constexpr std::uint32_t kCommandSpecifierInvalid = 0x0504'0001;
inline constexpr std::uint32_t kInvalidBlockSize = 0x0504'0002;
inline constexpr std::uint32_t kInvalidSequenceNumber = 0x0504'0003;
inline constexpr std::uint32_t kCrcError = 0x0504'0004;
inline constexpr std::uint32_t kOutOfMemory = 0x0504'0005;
inline constexpr std::uint32_t kUnsupportedAccess = 0x0601'0000;
inline constexpr std::uint32_t kReadWriteOnly = 0x0601'0001;
inline constexpr std::uint32_t kWriteReadOnly = 0x0601'0002;
inline constexpr std::uint32_t kObjectDoesNotExist = 0x0602'0000;
inline constexpr std::uint32_t kObjectCannotBeMapped = 0x0604'0041;
inline constexpr std::uint32_t kPdoLengthExceeded = 0x0604'0042;
inline constexpr std::uint32_t kGeneralParameterIncompatibility = 0x0604'0043;
inline constexpr std::uint32_t kGeneralInternalIncompatibility = 0x0604'0047;
inline constexpr std::uint32_t kHardwareError = 0x0606'0000;
inline constexpr std::uint32_t kLengthMismatch = 0x0607'0010;
inline constexpr std::uint32_t kLengthTooHigh = 0x0607'0012;
inline constexpr std::uint32_t kLengthTooLow = 0x0607'0013;
inline constexpr std::uint32_t kSubIndexDoesNotExist = 0x0609'0011;
inline constexpr std::uint32_t kInvalidValue = 0x0609'0030;
inline constexpr std::uint32_t kValueTooHigh = 0x0609'0031;
inline constexpr std::uint32_t kValueTooLow = 0x0609'0032;
inline constexpr std::uint32_t kMaxLessThanMin = 0x0609'0036;
inline constexpr std::uint32_t kResourceNotAvailable = 0x060A'0023;
inline constexpr std::uint32_t kGeneralError = 0x0800'0000;
inline constexpr std::uint32_t kCannotTransfer = 0x0800'0020;
inline constexpr std::uint32_t kCannotTransferLocalControl = 0x0800'0021;
inline constexpr std::uint32_t kCannotTransferDeviceState = 0x0800'0022;
inline constexpr std::uint32_t kNoObjectDictionary = 0x0800'0023;
inline constexpr std::uint32_t kNoDataAvailable = 0x0800'0024;
}  // namespace abort_code

struct AbortCodeInfo {
  std::uint32_t code;
  const char* name;
};

// Every abort code CiA 301 defines, in its table's order.
inline constexpr AbortCodeInfo kAbortCodes[] = {
    {abort_code::kToggleBitNotAlternated, "toggle bit not alternated"},
    {abort_code::kSdoProtocolTimedOut, "SDO protocol timed out"},
    {abort_code::kCommandSpecifierInvalid, "client/server command specifier not valid or unknown"},
    {abort_code::kInvalidBlockSize, "invalid block size"},
    {abort_code::kInvalidSequenceNumber, "invalid sequence number"},
    {abort_code::kCrcError, "CRC error"},
    {abort_code::kOutOfMemory, "out of memory"},
    {abort_code::kUnsupportedAccess, "unsupported access to an object"},
    {abort_code::kReadWriteOnly, "attempt to read a write only object"},
    {abort_code::kWriteReadOnly, "attempt to write a read only object"},
    {abort_code::kObjectDoesNotExist, "object does not exist in the object dictionary"},
    {abort_code::kObjectCannotBeMapped, "object cannot be mapped to the PDO"},
    {abort_code::kPdoLengthExceeded,
     "the number and length of the objects to be mapped would exceed PDO length"},
    {abort_code::kGeneralParameterIncompatibility, "general parameter incompatibility reason"},
    {abort_code::kGeneralInternalIncompatibility, "general internal incompatibility in the device"},
    {abort_code::kHardwareError, "access failed due to a hardware error"},
    {abort_code::kLengthMismatch, "data type does not match, length of service parameter does not match"},
    {abort_code::kLengthTooHigh, "data type does not match, length of service parameter too high"},
    {abort_code::kLengthTooLow, "data type does not match, length of service parameter too low"},
    {abort_code::kSubIndexDoesNotExist, "sub-index does not exist"},
    {abort_code::kInvalidValue, "invalid value for parameter"},
    {abort_code::kValueTooHigh, "value of parameter written too high"},
    {abort_code::kValueTooLow, "value of parameter written too low"},
    {abort_code::kMaxLessThanMin, "maximum value is less than minimum value"},
    {abort_code::kResourceNotAvailable, "resource not available: SDO connection"},
    {abort_code::kGeneralError, "general error"},
    {abort_code::kCannotTransfer, "data cannot be transferred or stored to the application"},
    {abort_code::kCannotTransferLocalControl,
     "data cannot be transferred or stored to the application because of local control"},
    {abort_code::kCannotTransferDeviceState,
     "data cannot be transferred or stored to the application because of the present device state"},
    {abort_code::kNoObjectDictionary,
     "object dictionary dynamic generation fails or no object dictionary is present"},
    {abort_code::kNoDataAvailable, "no data available"},
};
inline constexpr std::size_t kAbortCodeCount = std::size(kAbortCodes);

constexpr bool is_standard_abort_code(std::uint32_t code) {
  for (const AbortCodeInfo& a : kAbortCodes)
    if (a.code == code) return true;
  return false;
}

constexpr const char* abort_code_name(std::uint32_t code) {
  for (const AbortCodeInfo& a : kAbortCodes)
    if (a.code == code) return a.name;
  return "unknown abort code";
}

}  // namespace fj::protocol::canopen
