// configure_bus in a build without libinih (libinih-dev): it reads no EDS, so every bus file
// is refused with the package to install (fj/sim/canopen_bus_config.hpp).
#include "fj/sim/canopen_bus_config.hpp"

namespace fj::sim::canopen {

std::size_t BusConfig::defect_count() const { return 0; }

std::string BusConfig::describe() const { return error; }

BusConfig configure_bus(const std::string& bus_path, const std::string&) {
  BusConfig out;
  out.error = bus_path + ": this build reads no EDS files (configure it with libinih-dev installed)";
  return out;
}

bool eds_support() { return false; }

}  // namespace fj::sim::canopen
