#pragma once
// A CANopen bus file (YAML: per drive its node id, EDS, expected identity and boot options;
// docs/drives.md) checked against each drive's EDS (CiA 306) and turned into the drives' boot
// tables. fj-canopen-config writes them out; fj-sim, fj-controller and fj-replay boot from them
// when a scenario names the file (hardware.cia402_boot_bus). Host only (heap, strings).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fj/protocol/canopen_boot_table.hpp"

namespace fj::sim::canopen {

struct BusNode {
  std::uint8_t node_id = 0;
  std::string eds_path;  // resolved: relative to the bus file, or the default EDS
  std::optional<protocol::canopen::DriveIdentity> identity;  // bus file's; absent: the EDS's
  protocol::canopen::DefaultBootOptions boot;
};

struct ConfiguredDrive {
  BusNode node;
  protocol::canopen::DefaultBootTable table;  // the identity compared and the writes
  std::vector<std::string> names;             // the EDS's ParameterName of each write
  // One message per defect, each naming the node and the object (or the identity field); empty:
  // the drive's EDS fits the boot sequence.
  std::vector<std::string> defects;
};

struct BusConfig {
  std::vector<ConfiguredDrive> drives;  // in bus-file order
  // Bad input that stops the reading (an unreadable or malformed bus file or EDS); the drives
  // read before it are kept.
  std::string error;
  std::size_t defect_count() const;
  bool ok() const { return error.empty() && defect_count() == 0; }
  // The error, else every defect, one per line; empty when ok().
  std::string describe() const;
};

// Reads the bus file and each drive's EDS (default_eds for an entry that names none).
BusConfig configure_bus(const std::string& bus_path, const std::string& default_eds = "");

// True when this build reads EDS files (libinih); configure_bus otherwise returns an error.
bool eds_support();

}  // namespace fj::sim::canopen
