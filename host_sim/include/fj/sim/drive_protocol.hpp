#pragma once
// Which protocol the simulated drives speak (scenario `hardware.drive_protocol`), and with them
// the firmware's DriveBus (docs/drives.md).
#include <cstdint>

namespace fj::sim {

enum class DriveProtocol : std::uint8_t {
  kCanSimple = 0,  // ODrive CANSimple: node ids 0x00..0x1F
  kCia402 = 1,     // CANopen CiA 402, cyclic synchronous torque: node ids 1..127
};

constexpr const char* describe(DriveProtocol p) {
  return p == DriveProtocol::kCia402 ? "cia402" : "odrive";
}

}  // namespace fj::sim
