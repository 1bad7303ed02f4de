#pragma once
// The simulated CiA 402 drive's object dictionary (SimCia402Drive) as constants: the same
// entries as its EDS, host_sim/drives/flexjoint_cia402_sim.eds (the test
// sim_cia402_eds_test checks that loading the EDS gives this table, entry by entry), so a
// target image holds the dictionary without a file system. Defaults are factory defaults:
// heartbeat off, no mode of operation, rated torque 1000 mN m, flexjoint's PDO mapping.
#include <array>
#include <cstdint>

#include "fj/sim/canopen_od.hpp"

namespace fj::sim::canopen {

// 0x1018: the simulated drive's identity (the vendor id is not one the CiA assigned).
inline constexpr std::uint32_t kSimVendorId = 0x464A5349;
inline constexpr std::uint32_t kSimProductCode = 0x00000402;
inline constexpr std::uint32_t kSimRevision = 0x00010000;

namespace detail {
using E = ObjectEntry;
}  // namespace detail

inline constexpr auto kSimCia402Objects = [] {
  using detail::E;
  return std::array{
    E{0x1000, 0, DataType::kUnsigned32, Access::kRo, false, 0x20192, false, false, false, 0, 0, "Device type", nullptr},
    E{0x1001, 0, DataType::kUnsigned8, Access::kRo, false, 0, false, false, false, 0, 0, "Error register", nullptr},
    E{0x1018, 0, DataType::kUnsigned8, Access::kRo, false, 4, false, false, false, 0, 0, "Highest sub-index supported", nullptr},
    E{0x1018, 1, DataType::kUnsigned32, Access::kRo, false, 0x464A5349, false, false, false, 0, 0, "Vendor-ID", nullptr},
    E{0x1018, 2, DataType::kUnsigned32, Access::kRo, false, 0x402, false, false, false, 0, 0, "Product code", nullptr},
    E{0x1018, 3, DataType::kUnsigned32, Access::kRo, false, 0x10000, false, false, false, 0, 0, "Revision number", nullptr},
    E{0x1018, 4, DataType::kUnsigned32, Access::kRo, false, 0, false, false, false, 0, 0, "Serial number", nullptr},
    E{0x1006, 0, DataType::kUnsigned32, Access::kRw, false, 0, false, false, false, 0, 0, "Communication cycle period", nullptr},
    E{0x1008, 0, DataType::kVisibleString, Access::kConst, false, 0, false, false, false, 0, 0, "Manufacturer device name", "flexjoint simulated CiA 402 drive"},
    E{0x1017, 0, DataType::kUnsigned16, Access::kRw, false, 0, false, false, false, 0, 0, "Producer heartbeat time", nullptr},
    E{0x1400, 0, DataType::kUnsigned8, Access::kConst, false, 5, false, false, false, 0, 0, "Highest sub-index supported", nullptr},
    E{0x1400, 1, DataType::kUnsigned32, Access::kRw, false, 0x200, true, false, false, 0, 0, "COB-ID used by RPDO", nullptr},
    E{0x1400, 2, DataType::kUnsigned8, Access::kRw, false, 1, false, true, true, 0, 240, "Transmission type", nullptr},
    E{0x1400, 5, DataType::kUnsigned16, Access::kRw, false, 0, false, false, false, 0, 0, "Event timer", nullptr},
    E{0x1401, 0, DataType::kUnsigned8, Access::kConst, false, 2, false, false, false, 0, 0, "Highest sub-index supported", nullptr},
    E{0x1401, 1, DataType::kUnsigned32, Access::kRw, false, 0x300, true, false, false, 0, 0, "COB-ID used by RPDO", nullptr},
    E{0x1401, 2, DataType::kUnsigned8, Access::kRw, false, 1, false, true, true, 0, 240, "Transmission type", nullptr},
    E{0x1402, 0, DataType::kUnsigned8, Access::kConst, false, 2, false, false, false, 0, 0, "Highest sub-index supported", nullptr},
    E{0x1402, 1, DataType::kUnsigned32, Access::kRw, false, 0x400, true, false, false, 0, 0, "COB-ID used by RPDO", nullptr},
    E{0x1402, 2, DataType::kUnsigned8, Access::kRw, false, 1, false, true, true, 0, 240, "Transmission type", nullptr},
    E{0x1403, 0, DataType::kUnsigned8, Access::kConst, false, 2, false, false, false, 0, 0, "Highest sub-index supported", nullptr},
    E{0x1403, 1, DataType::kUnsigned32, Access::kRw, false, 0x500, true, false, false, 0, 0, "COB-ID used by RPDO", nullptr},
    E{0x1403, 2, DataType::kUnsigned8, Access::kRw, false, 1, false, true, true, 0, 240, "Transmission type", nullptr},
    E{0x1600, 0, DataType::kUnsigned8, Access::kRw, false, 2, false, true, true, 0, 4, "Number of mapped objects", nullptr},
    E{0x1600, 1, DataType::kUnsigned32, Access::kRw, false, 0x60400010, false, false, false, 0, 0, "Mapped object 1", nullptr},
    E{0x1600, 2, DataType::kUnsigned32, Access::kRw, false, 0x60710010, false, false, false, 0, 0, "Mapped object 2", nullptr},
    E{0x1600, 3, DataType::kUnsigned32, Access::kRw, false, 0, false, false, false, 0, 0, "Mapped object 3", nullptr},
    E{0x1600, 4, DataType::kUnsigned32, Access::kRw, false, 0, false, false, false, 0, 0, "Mapped object 4", nullptr},
    E{0x1601, 0, DataType::kUnsigned8, Access::kRw, false, 0, false, true, true, 0, 0, "Number of mapped objects", nullptr},
    E{0x1602, 0, DataType::kUnsigned8, Access::kRw, false, 0, false, true, true, 0, 0, "Number of mapped objects", nullptr},
    E{0x1603, 0, DataType::kUnsigned8, Access::kRw, false, 0, false, true, true, 0, 0, "Number of mapped objects", nullptr},
    E{0x1800, 0, DataType::kUnsigned8, Access::kConst, false, 2, false, false, false, 0, 0, "Highest sub-index supported", nullptr},
    E{0x1800, 1, DataType::kUnsigned32, Access::kRw, false, 0x180, true, false, false, 0, 0, "COB-ID used by TPDO", nullptr},
    E{0x1800, 2, DataType::kUnsigned8, Access::kRw, false, 1, false, true, true, 1, 240, "Transmission type", nullptr},
    E{0x1801, 0, DataType::kUnsigned8, Access::kConst, false, 2, false, false, false, 0, 0, "Highest sub-index supported", nullptr},
    E{0x1801, 1, DataType::kUnsigned32, Access::kRw, false, 0x280, true, false, false, 0, 0, "COB-ID used by TPDO", nullptr},
    E{0x1801, 2, DataType::kUnsigned8, Access::kRw, false, 1, false, true, true, 1, 240, "Transmission type", nullptr},
    E{0x1802, 0, DataType::kUnsigned8, Access::kConst, false, 2, false, false, false, 0, 0, "Highest sub-index supported", nullptr},
    E{0x1802, 1, DataType::kUnsigned32, Access::kRw, false, 0x380, true, false, false, 0, 0, "COB-ID used by TPDO", nullptr},
    E{0x1802, 2, DataType::kUnsigned8, Access::kRw, false, 1, false, true, true, 1, 240, "Transmission type", nullptr},
    E{0x1803, 0, DataType::kUnsigned8, Access::kConst, false, 2, false, false, false, 0, 0, "Highest sub-index supported", nullptr},
    E{0x1803, 1, DataType::kUnsigned32, Access::kRw, false, 0x480, true, false, false, 0, 0, "COB-ID used by TPDO", nullptr},
    E{0x1803, 2, DataType::kUnsigned8, Access::kRw, false, 1, false, true, true, 1, 240, "Transmission type", nullptr},
    E{0x1A00, 0, DataType::kUnsigned8, Access::kRw, false, 2, false, true, true, 0, 4, "Number of mapped objects", nullptr},
    E{0x1A00, 1, DataType::kUnsigned32, Access::kRw, false, 0x60410010, false, false, false, 0, 0, "Mapped object 1", nullptr},
    E{0x1A00, 2, DataType::kUnsigned32, Access::kRw, false, 0x60770010, false, false, false, 0, 0, "Mapped object 2", nullptr},
    E{0x1A00, 3, DataType::kUnsigned32, Access::kRw, false, 0, false, false, false, 0, 0, "Mapped object 3", nullptr},
    E{0x1A00, 4, DataType::kUnsigned32, Access::kRw, false, 0, false, false, false, 0, 0, "Mapped object 4", nullptr},
    E{0x1A01, 0, DataType::kUnsigned8, Access::kRw, false, 2, false, true, true, 0, 4, "Number of mapped objects", nullptr},
    E{0x1A01, 1, DataType::kUnsigned32, Access::kRw, false, 0x60640020, false, false, false, 0, 0, "Mapped object 1", nullptr},
    E{0x1A01, 2, DataType::kUnsigned32, Access::kRw, false, 0x606C0020, false, false, false, 0, 0, "Mapped object 2", nullptr},
    E{0x1A01, 3, DataType::kUnsigned32, Access::kRw, false, 0, false, false, false, 0, 0, "Mapped object 3", nullptr},
    E{0x1A01, 4, DataType::kUnsigned32, Access::kRw, false, 0, false, false, false, 0, 0, "Mapped object 4", nullptr},
    E{0x1A02, 0, DataType::kUnsigned8, Access::kRw, false, 0, false, true, true, 0, 0, "Number of mapped objects", nullptr},
    E{0x1A03, 0, DataType::kUnsigned8, Access::kRw, false, 0, false, true, true, 0, 0, "Number of mapped objects", nullptr},
    E{0x603F, 0, DataType::kUnsigned16, Access::kRo, true, 0, false, false, false, 0, 0, "Error code", nullptr},
    E{0x6040, 0, DataType::kUnsigned16, Access::kRww, true, 0, false, false, false, 0, 0, "Controlword", nullptr},
    E{0x6041, 0, DataType::kUnsigned16, Access::kRo, true, 0, false, false, false, 0, 0, "Statusword", nullptr},
    E{0x6060, 0, DataType::kInteger8, Access::kRw, true, 0, false, true, true, 0, 10, "Modes of operation", nullptr},
    E{0x6061, 0, DataType::kInteger8, Access::kRo, true, 0, false, false, false, 0, 0, "Modes of operation display", nullptr},
    E{0x6064, 0, DataType::kInteger32, Access::kRo, true, 0, false, false, false, 0, 0, "Position actual value", nullptr},
    E{0x606C, 0, DataType::kInteger32, Access::kRo, true, 0, false, false, false, 0, 0, "Velocity actual value", nullptr},
    E{0x6071, 0, DataType::kInteger16, Access::kRww, true, 0, false, false, false, 0, 0, "Target torque", nullptr},
    E{0x6076, 0, DataType::kUnsigned32, Access::kRw, false, 0x3E8, false, true, false, 1, 0, "Motor rated torque", nullptr},
    E{0x6077, 0, DataType::kInteger16, Access::kRo, true, 0, false, false, false, 0, 0, "Torque actual value", nullptr},
    E{0x6502, 0, DataType::kUnsigned32, Access::kRo, false, 0x200, false, false, false, 0, 0, "Supported drive modes", nullptr},
  };
}();

}  // namespace fj::sim::canopen
