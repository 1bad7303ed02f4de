#pragma once
// The firmware path of fj-sim, and its composition root: a SimCanBus, the HardwareRig (plant,
// simulated drives and link encoders), and the FirmwareLoop around the scenario's controller,
// all built from the scenario's `hardware` section. Used by fj-sim (runner.cpp) and by the
// fault-injection tests, which drive tick() and advance() themselves.
//
// Boot: the loop runs Boot -> WaitForDrives -> Enable -> Run against the rig with the plant
// braked (held at the initial state, as a real arm sits on its brakes until the drives are in
// closed loop), so the run starts from the same state as the direct path. The tick that enters
// Run is the run's tick 0 (controller time 0). Thereafter: tick k, then the rig advances one
// period with the torques the drives received.
#include <cmath>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "fj/loop/firmware_loop.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/hardware_rig.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/sim_can_bus.hpp"

namespace fj::sim {

template <std::size_t N>
struct FirmwarePathConfig {
  SimCanBusOptions bus;
  HardwareRigOptions<N> rig;
  LoopOptions<double, N> loop;
  std::uint64_t period_us = 1000;
};

template <std::size_t N>
FirmwarePathConfig<N> build_firmware_path_config(const Scenario& sc) {
  const HardwareSpec& h = sc.hardware;
  FirmwarePathConfig<N> c;
  const double period_us = sc.period_s * 1e6;
  if (std::fabs(period_us - std::round(period_us)) > 1e-6 || period_us < 1)
    throw ScenarioError(sc.name + ": control.period_s: the firmware path needs a whole number of microseconds");
  c.period_us = static_cast<std::uint64_t>(std::llround(period_us));
  auto pick = [](const std::vector<double>& v, std::size_t j, double dflt) {
    return v.empty() ? dflt : v.at(j);
  };
  c.bus.seed = static_cast<std::uint64_t>(h.seed);
  c.bus.drop_probability = h.bus_drop_probability;
  c.bus.latency_us = static_cast<std::uint32_t>(h.bus_latency_us);
  c.bus.latency_jitter_us = static_cast<std::uint32_t>(h.bus_latency_jitter_us);
  c.bus.bitrate_bps = h.bus_bitrate_bps;

  c.rig.plant_substeps = static_cast<std::uint32_t>(sc.plant_substeps);
  for (std::size_t j = 0; j < N; ++j) {
    const auto cpr = static_cast<std::uint32_t>(pick(h.link_encoder_counts_per_rev, j, 1048576.0));
    auto& enc = c.rig.layout.link_encoders[j];
    enc.node_id = static_cast<std::uint8_t>(protocol::link::kFirstNodeId + j);
    enc.counts_per_rev = cpr;
    enc.min_position_counts = 0;
    enc.max_position_counts = static_cast<std::int32_t>(cpr - 1);
    enc.zero_offset_counts = static_cast<std::int32_t>(cpr / 2);  // angles in [-pi, pi)
    c.rig.layout.drive_node_ids[j] = static_cast<std::uint8_t>(j);
    c.rig.drives[j].conversion.gear_ratio = pick(h.gear_ratio, j, 100.0);
    c.rig.drives[j].watchdog_timeout_us = static_cast<std::uint32_t>(h.watchdog_timeout_us);
    c.rig.drives[j].encoder_period_us = static_cast<std::uint32_t>(c.period_us);
    c.rig.link_encoders[j].period_us = static_cast<std::uint32_t>(c.period_us);
    c.rig.link_encoders[j].noise_counts = pick(h.link_encoder_noise_counts, j, 0.0);
    c.rig.link_encoders[j].seed = static_cast<std::uint64_t>(h.seed) * 1000 + j + 1;
    c.loop.drives[j] = c.rig.drives[j].conversion;
    c.loop.torque_limit_Nm(static_cast<int>(j)) = pick(h.loop_torque_limit_Nm, j, 50.0);
  }
  c.loop.period_s = sc.period_s;
  c.loop.bus = c.rig.layout;
  c.loop.torque_slew_Nm_per_s.setConstant(h.loop_torque_slew_Nm_per_s);
  c.loop.stale_after_ticks = static_cast<std::uint32_t>(h.stale_after_ticks);
  c.loop.heartbeat_timeout_ticks = static_cast<std::uint32_t>(h.heartbeat_timeout_ticks);
  c.loop.link_velocity = h.link_velocity == "estimated" ? VelocitySource::kEstimated : VelocitySource::kReported;
  c.loop.motor_velocity = h.motor_velocity == "estimated" ? VelocitySource::kEstimated : VelocitySource::kReported;
  c.loop.estimator_bandwidth_rad_s = h.estimator_bandwidth_rad_s;
  const ConfigStatus s = c.loop.validate();
  if (!s.ok()) throw ScenarioError(sc.name + ": " + s.field + ": " + describe(s.error));
  return c;
}

template <class Model, class Controller>
class FirmwarePath {
 public:
  static constexpr int kN = Model::kDof;
  static constexpr std::size_t N = static_cast<std::size_t>(kN);
  // Boot must reach Run within this (the drives' first closed-loop heartbeat comes within one
  // heartbeat period, 100 ms).
  static constexpr Tick kMaxBootTicks = 5000;

  FirmwarePath(const Scenario& sc, const Model& truth, Controller& ctrl)
      : cfg_(build_firmware_path_config<N>(sc)), bus_(cfg_.bus), endpoint_(bus_.attach("firmware")),
        rig_(bus_, Plant<Model>(truth, build_plant_options<kN>(sc.plant)),
             build_initial_state<kN>(sc.initial), cfg_.rig),
        loop_(cfg_.loop, ctrl, endpoint_) {
    rig_.set_brake(true);
    for (; k_ < kMaxBootTicks; ++k_) {
      loop_.tick(k_);
      if (loop_.state() == LoopState::kRun) break;
      rig_.advance(cfg_.period_us);
    }
    if (loop_.state() != LoopState::kRun)
      throw ScenarioError(sc.name + ": firmware path: the loop did not reach Run during boot (state " +
                          describe(loop_.state()) + ", fault " +
                          std::to_string(static_cast<int>(loop_.latched_fault())) + ")");
    boot_ticks_ = k_;
    ++k_;
    rig_.set_brake(false);
  }

  const PlantState<double, kN>& state() const { return rig_.state(); }
  const Plant<Model>& plant() const { return rig_.plant(); }

  // One firmware tick at the next tick number.
  void tick() { loop_.tick(k_++); }

  std::string control(Controller&, std::size_t i, double t, Vec<double, kN>& tau_Nm) {
    if (i > 0) tick();
    if (loop_.state() != LoopState::kRun) {
      const Fault f = loop_.latched_fault();
      return "firmware loop left Run at t=" + std::to_string(t) + ": " + describe(loop_.state()) +
             ", fault " + std::to_string(static_cast<int>(f)) + " (" + describe(f) + ")";
    }
    tau_Nm = loop_.last_torque_Nm();
    return {};
  }

  void advance(const Vec<double, kN>&) { advance(); }
  void advance() { rig_.advance(cfg_.period_us); }
  Tick next_tick() const { return k_; }
  std::uint64_t period_us() const { return cfg_.period_us; }

  void summarize(nlohmann::json& s) const {
    const LoopStats& st = loop_.stats();
    const auto bus = bus_.totals();
    s["path"] = "firmware";
    s["firmware"] = {
        {"boot_ticks", boot_ticks_},
        {"final_state", describe(loop_.state())},
        {"latched_fault", static_cast<int>(loop_.latched_fault())},
        {"frames_received", st.frames_received},
        {"frames_accepted", st.frames_accepted},
        {"frames_rejected", st.frames_rejected},
        {"frames_sent", st.frames_sent},
        {"send_busy", st.send_busy},
        {"send_error", st.send_error},
        {"link_frames_lost", st.link_frames_lost},
        {"missed_ticks", st.missed_ticks},
        {"torque_saturated_ticks", st.torque_saturated_ticks},
        {"torque_slew_limited_ticks", st.torque_slew_limited_ticks},
        {"bus_frames_dropped", bus.frames_dropped},
        {"bus_rx_overruns", bus.rx_overruns},
    };
  }

  FirmwareLoop<Controller>& loop() { return loop_; }
  HardwareRig<Model>& rig() { return rig_; }
  SimCanBus& bus() { return bus_; }

 private:
  FirmwarePathConfig<N> cfg_;
  SimCanBus bus_;
  SimCanEndpoint& endpoint_;
  HardwareRig<Model> rig_;
  FirmwareLoop<Controller> loop_;
  Tick k_ = 0;
  Tick boot_ticks_ = 0;
};

}  // namespace fj::sim
