#pragma once
// summary.json's firmware.cia402_boot (boot by SDO, hardware.cia402_boot: sdo): per drive its
// node, boot phase, ticks from NMT reset communication to NMT start (of its last boot), reboots
// configured again, retries, SDO frames exchanged and any latched boot fault. fj-sim's firmware
// path and fj-controller write it with these keys, so a HIL run and fj-sim compare key by key.
#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "fj/protocol/canopen_boot_sequence.hpp"
#include "fj/sim/any_drive_bus.hpp"

namespace fj::sim {

// Null when the drives do not boot by SDO (CANSimple, or CiA 402 without boot tables).
template <std::size_t N>
nlohmann::json cia402_boot_json(const AnyDriveBus<N>& drives) {
  if (drives.cia402_boot(0) == nullptr) return nullptr;
  nlohmann::json boot = nlohmann::json::array();
  for (std::size_t j = 0; j < N; ++j) {
    const auto& b = *drives.cia402_boot(j);
    boot.push_back({{"node", b.node()}, {"phase", describe(b.phase())}, {"boot_ticks", b.boot_ticks()},
                    {"restarts", b.restarts()}, {"retries", b.retries()},
                    {"sdo_frames_sent", b.sdo().frames_sent()},
                    {"sdo_frames_received", b.sdo().frames_received()},
                    {"fault", b.faulted() ? std::string(protocol::canopen::format_boot_fault(b.fault()).data())
                                          : std::string()}});
  }
  return boot;
}

}  // namespace fj::sim
