#pragma once
// Helpers shared by the simulated-hardware tests.
#include <cstdint>
#include <vector>

#include "fj/hal/can_bus.hpp"
#include "fj/hal/can_frame.hpp"
#include "fj/sim/sim_can_bus.hpp"

namespace fj::test {

// A bus without serialisation, latency or loss: a frame sent at t arrives at t.
inline sim::SimCanBusOptions ideal_bus(std::uint64_t seed = 1) {
  sim::SimCanBusOptions o;
  o.seed = seed;
  o.bitrate_bps = 0.0;
  return o;
}

inline hal::CanFrame data_frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t first_byte = 0) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  f.data[0] = first_byte;
  return f;
}

// Everything waiting in an endpoint's receive queue, oldest first.
inline std::vector<hal::CanFrame> drain(hal::CanBus& can) {
  std::vector<hal::CanFrame> out;
  hal::CanFrame f;
  while (can.receive(f) == hal::IoResult::kOk) out.push_back(f);
  return out;
}

}  // namespace fj::test
