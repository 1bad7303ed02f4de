#pragma once
// The boot tables fj-sim's CiA 402 master writes to the simulated drives when a scenario says
// hardware.cia402_boot: sdo. Each drive gets the default table (flexjoint's fixed mapping,
// fj/protocol/canopen_boot_table.hpp) with the simulated drive's identity (sim_cia402_od.hpp,
// the values of host_sim/drives/flexjoint_cia402_sim.eds), its rated torque, its heartbeat
// time and its RPDO timeout (the rig's drive watchdog), so a drive booted with factory defaults
// ends configured as one that stored the mapping.
#include <array>
#include <cstddef>
#include <cstdint>

#include "fj/protocol/canopen_boot_sequence.hpp"
#include "fj/protocol/canopen_boot_table.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"
#include "fj/sim/hardware_rig.hpp"
#include "fj/sim/sim_cia402_od.hpp"

namespace fj::sim {

namespace detail {
// Microseconds to whole milliseconds, rounded up, as a u16 object holds them.
constexpr std::uint16_t ms_u16_of_us(std::uint64_t us) {
  const std::uint64_t ms = (us + 999) / 1000;
  return static_cast<std::uint16_t>(ms > 0xFFFF ? 0xFFFF : ms);
}
}  // namespace detail

template <std::size_t N>
std::array<protocol::cia402::BusBootTable, N> cia402_boot_tables(const HardwareRigOptions<N>& rig) {
  std::array<protocol::cia402::BusBootTable, N> t{};
  for (std::size_t j = 0; j < N; ++j) {
    protocol::canopen::DefaultBootOptions o;
    o.rated_torque_mNm = rig.cia402[j].torque.rated_torque_mNm;
    o.heartbeat_ms = detail::ms_u16_of_us(rig.drives[j].heartbeat_period_us);
    o.rpdo_timeout_ms = detail::ms_u16_of_us(rig.drives[j].watchdog_timeout_us);
    t[j] = protocol::cia402::to_bus_boot_table(protocol::canopen::default_boot_table(
        rig.layout.drive_node_ids[j], {canopen::kSimVendorId, canopen::kSimProductCode, canopen::kSimRevision}, o));
  }
  return t;
}

// In loop ticks of `period_us`: an SDO answer within 100 ms (the simulated drive answers within
// a tick; CiA 301 leaves the time to the master), the boot-up message within the drives' boot
// time plus 1 s (NMT reset communication answers at once).
template <std::size_t N>
protocol::canopen::BootTimeouts cia402_boot_timeouts(std::uint64_t period_us, const HardwareRigOptions<N>& rig) {
  const std::uint64_t p = period_us > 0 ? period_us : 1;
  std::uint64_t boot_us = 0;
  for (std::size_t j = 0; j < N; ++j)
    if (rig.drives[j].boot_time_us > boot_us) boot_us = rig.drives[j].boot_time_us;
  protocol::canopen::BootTimeouts t;
  t.sdo_timeout_ticks = (100'000 + p - 1) / p;
  t.bootup_timeout_ticks = (boot_us + 1'000'000 + p - 1) / p;
  return t;
}

}  // namespace fj::sim
