#pragma once
// The scenario's `faults` (FaultSpec) applied to a HardwareRig, in run ticks: the one place
// where fj-sim's firmware path and fj-plant (lockstep and real time) turn a fault time into an
// action, so the same scenario file injects the same fault on the same tick in both.
//
// Contract: call apply(run_tick) once per control period, after that period's firmware tick
// (its commands are on the bus) and before the rig advances; run_tick 0 is the tick that
// entered Run; a repeated or earlier run_tick does nothing. A fault at at_s fires on run_tick == round(at_s / period_s). The malformed frame
// is sent from `injector`, an endpoint attached after the rig with receiving disabled (attach
// order decides arbitration ties, so both paths attach it at the same place).
#include <cmath>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "fj/hal/can_frame.hpp"
#include "fj/protocol/cia402.hpp"
#include "fj/protocol/odrive_cansimple.hpp"
#include "fj/sim/hardware_rig.hpp"
#include "fj/sim/scenario.hpp"

namespace fj::sim {

// The injected malformed frame: drive 0's feedback with DLC 4 (the decoder wants 8), as a
// miswired or misconfigured node would send it: CANSimple Get_Encoder_Estimates, or CiA 402 TPDO2.
inline hal::CanFrame malformed_encoder_estimates(std::uint8_t drive_node,
                                                 DriveProtocol speaks = DriveProtocol::kCanSimple) {
  hal::CanFrame f;
  f.id = speaks == DriveProtocol::kCia402
             ? protocol::cia402::cob_id_tpdo2(drive_node)
             : (std::uint32_t{drive_node} << protocol::odrive::kNodeShift) |
                   static_cast<std::uint32_t>(protocol::odrive::Cmd::kGetEncoderEstimates);
  f.dlc = 4;
  return f;
}

class FaultSchedule {
 public:
  FaultSchedule(const FaultSpec& spec, double period_s) : spec_(spec), period_s_(period_s) {}

  bool any() const { return spec_.any(); }

  template <class Model, class Bus, class Endpoint>
  void apply(std::int64_t run_tick, HardwareRig<Model, Bus>& rig, Bus& bus, Endpoint& injector,
             std::uint8_t malformed_node) {
    if (!spec_.any() || run_tick <= last_run_tick_) return;  // once per run tick
    last_run_tick_ = run_tick;
    const double at_s = static_cast<double>(run_tick) * period_s_;
    if (due(spec_.silence_at_s, run_tick)) {
      const auto for_us = static_cast<std::uint64_t>(std::llround(spec_.silence_for_s * 1e6));
      bus.silence(rig.now_us(), rig.now_us() + for_us);
      injected_.push_back({{"fault", "silence"}, {"run_tick", run_tick}, {"at_s", at_s}, {"for_s", spec_.silence_for_s}});
    }
    if (due(spec_.reboot_at_s, run_tick)) {
      rig.reboot_drive(static_cast<std::size_t>(spec_.reboot_drive));
      injected_.push_back({{"fault", "drive_reboot"}, {"joint", spec_.reboot_drive}, {"run_tick", run_tick}, {"at_s", at_s}});
    }
    if (due(spec_.glitch_at_s, run_tick)) {
      rig.encoder(static_cast<std::size_t>(spec_.glitch_encoder)).glitch(static_cast<std::uint32_t>(spec_.glitch_frames));
      injected_.push_back({{"fault", "encoder_glitch"}, {"joint", spec_.glitch_encoder},
                           {"frames", spec_.glitch_frames}, {"run_tick", run_tick}, {"at_s", at_s}});
    }
    if (due(spec_.malformed_at_s, run_tick)) {
      const hal::IoResult r =
          injector.send(malformed_encoder_estimates(malformed_node, rig.options().drive_protocol));
      injected_.push_back({{"fault", "malformed_frame"}, {"run_tick", run_tick}, {"at_s", at_s},
                           {"sent", r == hal::IoResult::kOk}});
    }
  }

  // One object per injected fault: {"fault", "run_tick", "at_s", ...}.
  const nlohmann::json& injected() const { return injected_; }

 private:
  bool due(double at_s, std::int64_t run_tick) const {
    return at_s >= 0 && std::llround(at_s / period_s_) == run_tick;
  }

  FaultSpec spec_;
  double period_s_;
  std::int64_t last_run_tick_ = -1;
  nlohmann::json injected_ = nlohmann::json::array();
};

}  // namespace fj::sim
