#pragma once
// The firmware path of fj-sim, and its composition root: one SimCanBus per bus of the
// scenario's hardware.bus_of_joint (one by default; the loop sees them as one hal::MultiCanBus
// that routes each drive's frames to its bus), the HardwareRig (plant, simulated drives and link
// encoders), and the FirmwareLoop around the scenario's controller, all built from the
// scenario's `hardware` section. Used by fj-sim (runner.cpp) and by the
// fault-injection tests, which drive tick() and advance() themselves.
//
// Boot: the loop runs Boot -> WaitForDrives -> Enable -> Run against the rig with the plant
// braked (held at the initial state, as a real arm sits on its brakes until the drives are in
// closed loop), so the run starts from the same state as the direct path. The tick that enters
// Run is the run's tick 0 (controller time 0). Thereafter: tick k, then the scenario's faults
// due on that run tick (fault_schedule.hpp), then the rig advances one period with the torques
// the drives received. fj-plant's lockstep mode keeps exactly this order, endpoint for endpoint
// ("firmware" there is its "bridge"), so a lockstep HIL run reproduces this path tick for tick.
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fj/hal/multi_can_bus.hpp"
#include "fj/loop/delay_compensated_controller.hpp"
#include "fj/loop/firmware_loop.hpp"
#include "fj/sim/any_drive_bus.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/cia402_boot_json.hpp"
#include "fj/sim/fault_schedule.hpp"
#include "fj/sim/firmware_path_config.hpp"
#include "fj/sim/hardware_rig.hpp"
#include "fj/sim/law_from_spec.hpp"
#include "fj/sim/law_from_spec.hpp"
#include "fj/sim/operator_policy.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/sim_can_bus.hpp"
#include "fj/sim/waypoint_sender.hpp"

namespace fj::sim {

// The scenario's hardware section as HardwareParams (an empty list takes the default for every
// joint). Throws ScenarioError when the period is not a whole number of microseconds or the
// loop options do not validate.
template <std::size_t N>
HardwareParams<N> hardware_params(const HardwareSpec& h) {
  HardwareParams<N> p;
  auto take = [](const std::vector<double>& v, std::array<double, N>& out) {
    if (!v.empty())
      for (std::size_t j = 0; j < N; ++j) out[j] = v.at(j);
  };
  take(h.gear_ratio, p.gear_ratio);
  take(h.link_encoder_counts_per_rev, p.link_encoder_counts_per_rev);
  take(h.link_encoder_noise_counts, p.link_encoder_noise_counts);
  take(h.loop_torque_limit_Nm, p.loop_torque_limit_Nm);
  take(h.max_deflection_rad, p.max_deflection_rad);
  take(h.max_start_offset_rad, p.max_start_offset_rad);
  p.start_blend_s = h.start_blend_s;
  p.link_velocity = h.link_velocity == "estimated" ? VelocitySource::kEstimated : VelocitySource::kReported;
  p.motor_velocity = h.motor_velocity == "estimated" ? VelocitySource::kEstimated : VelocitySource::kReported;
  p.estimator_bandwidth_rad_s = h.estimator_bandwidth_rad_s;
  p.bus_bitrate_bps = h.bus_bitrate_bps;
  p.bus_latency_us = h.bus_latency_us;
  p.bus_latency_jitter_us = h.bus_latency_jitter_us;
  p.bus_drop_probability = h.bus_drop_probability;
  p.seed = h.seed;
  p.watchdog_timeout_us = h.watchdog_timeout_us;
  p.drive_protocol = h.drive_protocol == "cia402" ? DriveProtocol::kCia402 : DriveProtocol::kCanSimple;
  p.cia402_rated_torque_mNm = h.cia402_rated_torque_mNm;
  p.cia402_counts_per_rev = h.cia402_counts_per_rev;
  p.cia402_sdo_boot = h.cia402_boot == "sdo";
  p.loop_torque_slew_Nm_per_s = h.loop_torque_slew_Nm_per_s;
  p.stale_after_s = h.stale_after_s;
  p.heartbeat_timeout_s = h.heartbeat_timeout_s;
  take(h.bus_of_joint, p.bus_of_joint);
  p.planner_bus = h.planner_bus;
  p.link_encoder_can_fd = h.link_encoder_frames == "can_fd";
  p.bus_data_bitrate_bps = h.bus_data_bitrate_bps;
  p.delay_compensation = h.delay_compensation == "predict" ? DelayCompensation::kPredict : DelayCompensation::kNone;
  p.link_age_ticks = h.link_age_ticks;
  p.motor_age_ticks = h.motor_age_ticks;
  p.command_delay_us = h.command_delay_us;
  p.prediction_substeps = h.prediction_substeps;
  return p;
}

template <std::size_t N>
FirmwarePathConfig<N> build_firmware_path_config(const Scenario& sc) {
  FirmwarePathConfig<N> c =
      firmware_path_config<N>(hardware_params<N>(sc.hardware), sc.period_s, sc.plant_substeps);
  // hardware.cia402_boot_bus: the tables its drives' EDS files gave (one per joint, checked by
  // the parser), in place of the default ones.
  // The drive's RPDO timeout is then what its table writes (0x1400 sub 5; none: 0, off), and
  // hardware.watchdog_timeout_us, the simulated drive's, must say the same.
  if (c.rig.cia402_sdo_boot && !sc.hardware.cia402_boot_tables.empty())
    for (std::size_t j = 0; j < N; ++j) {
      const auto& t = sc.hardware.cia402_boot_tables.at(j);
      std::uint32_t rpdo_timeout_ms = 0;
      for (std::size_t i = 0; i < t.n_writes; ++i)
        if (t.writes[i].index == protocol::canopen::kIndexRpdoCommBase && t.writes[i].subindex == protocol::canopen::kPdoSubEventTimer)
          rpdo_timeout_ms = t.writes[i].value;
      const std::uint64_t watchdog_us = c.rig.drives[j].watchdog_timeout_us;
      if (std::uint64_t{rpdo_timeout_ms} * 1000u != watchdog_us)
        throw ScenarioError(sc.name + ": hardware.cia402_boot_bus: node " + std::to_string(t.node_id) +
                            "'s rpdo_timeout_ms is " + std::to_string(rpdo_timeout_ms) +
                            ", but the drives' watchdog (hardware.watchdog_timeout_us) is " +
                            std::to_string(watchdog_us) + " us: the drive's RPDO timeout is what its boot writes");
      c.rig.cia402_boot_tables[j] = protocol::cia402::to_bus_boot_table(t);
    }
  // faults.cia402_*: the simulated drives' faults (joint indices checked by the parser).
  const FaultSpec& f = sc.faults;
  if (f.cia402_wrong_identity >= 0) c.rig.cia402_faults.at(static_cast<std::size_t>(f.cia402_wrong_identity)).wrong_identity = true;
  if (f.cia402_sdo_silent >= 0) c.rig.cia402_faults.at(static_cast<std::size_t>(f.cia402_sdo_silent)).sdo_silent = true;
  if (f.cia402_read_only_joint >= 0) {
    auto& ro = c.rig.cia402_faults.at(static_cast<std::size_t>(f.cia402_read_only_joint));
    ro.read_only_index = f.cia402_read_only_index;
    ro.read_only_subindex = f.cia402_read_only_subindex;
  }
  if (c.period_us == 0)
    throw ScenarioError(sc.name + ": control.period_s: the firmware path needs a whole number of microseconds");
  const ConfigStatus s = c.loop.validate();
  if (!s.ok()) throw ScenarioError(sc.name + ": " + s.field + ": " + describe(s.error));
  return c;
}

template <class Model, class Controller>
class FirmwarePath {
 public:
  static constexpr int kN = Model::kDof;
  static constexpr std::size_t N = static_cast<std::size_t>(kN);
  using S = typename Controller::T;  // the loop's scalar (float: as on the M4F)
  // Boot must reach Run within this (the drives' first closed-loop heartbeat comes within one
  // heartbeat period, 100 ms).
  static constexpr Tick kMaxBootTicks = 5000;

  // `stream`: the scenario's streamed trajectory (the controller tracks stream->ref), or null.
  // Its waypoints then travel as frames on a "planner" endpoint of the bus, into the loop's
  // WaypointAssembler; the first two are sent before boot (the loop enables the drives only once
  // it has a reference).
  FirmwarePath(const Scenario& sc, const Model& truth, Controller& ctrl,
               WaypointSender<kN>* stream = nullptr)
      : cfg_(build_firmware_path_config<N>(sc)), buses_(make_buses(cfg_)),
        can_(firmware_endpoints(buses_)),
        rig_(buses_of_joints(buses_, cfg_), Plant<Model>(truth, build_plant_options<kN>(sc.plant)),
             build_initial_state<kN>(sc.initial), cfg_.rig),
        injector_(fault_bus().attach("injector")), faults_(sc.faults, sc.period_s),
        policy_(sc.operator_policy, sc.period_s),
        drives_(Drives::for_rig(cfg_.rig)),
        predictor_(InScalar<S, Model>::of(build_controller_model(truth, sc.controller)),
                   cast_delay_options(cfg_.delay), static_cast<S>(sc.period_s)),
        compensated_(ctrl, predictor_), loop_(loop_options(cfg_.loop), compensated_, drives_, can_) {
    hal::route_drives(can_, drives_, cfg_.bus_of_joint);
    // The predictor learns the torque in force from the loop (after its limiter).
    compensated_.take_applied_torque(loop_.last_torque_Nm());
    if (const ConfigStatus st = predictor_.check_period_ns(whole_period_ns(sc.period_s)); !st.ok())
      throw ScenarioError(sc.name + ": " + st.field + ": " + describe(st.error));
    external_torques_ = sc.external_torques;
    if (!sc.joint_walls.empty()) throw ScenarioError(sc.name + ": joint_walls: the direct path only");
    if (sc.interaction.enabled) {
      const auto model = InScalar<S, Model>::of(build_controller_model(truth, sc.controller));
      monitor_.emplace(model, build_interaction_options<S, kN>(sc.interaction, sc.period_s, model));
      loop_.take_interaction(*monitor_);
    }
    if (const ConfigStatus st = can_.config_status(); !st.ok())
      throw ScenarioError(sc.name + ": hardware." + st.field + ": " + describe(st.error));
    if constexpr (!std::is_same_v<S, double>) {
      if (stream != nullptr) throw ScenarioError(sc.name + ": a streamed reference needs the loop in double");
    } else if (stream != nullptr) {
      SimCanEndpoint& planner = buses_.at(cfg_.planner_bus)->attach("planner");
      buses_[cfg_.planner_bus]->set_receive_enabled(planner, false);
      assembler_.emplace(stream->ref);
      loop_.take_waypoints(*assembler_);
      stream->to_bus(planner, cfg_.loop.bus.waypoint_node_id);
      stream->assembler = &*assembler_;
      stream->send_until(stream->period_s);
    }
    if (const ConfigStatus st = loop_.config_status(); !st.ok())
      throw ScenarioError(sc.name + ": " + st.field + ": " + describe(st.error));
    if (const ConfigStatus& st = rig_.config_status(); !st.ok())
      throw ScenarioError(sc.name + ": hardware: " + st.field + ": " + describe(st.error));
    fault_bus().set_receive_enabled(injector_, false);
    rig_.set_brake(true);
    for (; k_ < kMaxBootTicks; ++k_) {
      loop_.tick(k_);
      if (loop_.state() == LoopState::kRun) break;
      rig_.advance(cfg_.period_us);
    }
    if (loop_.state() != LoopState::kRun)
      throw ScenarioError(sc.name + ": firmware path: the loop did not reach Run during boot (state " +
                          describe(loop_.state()) + ", fault " +
                          std::to_string(static_cast<int>(loop_.latched_fault())) + ")" + boot_fault_text());
    boot_ticks_ = k_;
    ++k_;
    rig_.set_brake(false);
  }

  // The tick that entered Run (the run's tick 0) stepped the controller during boot.
  bool stepped_before_first_row() const { return true; }
  const PlantState<double, kN>& state() const { return rig_.state(); }
  const Plant<Model>& plant() const { return rig_.plant(); }
  // The loop's collision monitor (scenario `interaction`), or null; ticks from run_tick0().
  const auto* interaction() const { return loop_.interaction(); }
  Tick run_tick0() const { return boot_ticks_; }

  // One firmware tick at the next tick number (then the scenario's operator, if any).
  void tick() {
    loop_.tick(k_);
    if (policy_.any()) policy_.after_tick(k_, loop_);
    ++k_;
  }

  // Without an operator (scenario `operator`), the run ends when the loop leaves Run; with
  // one, it goes on, each tick's torque what the loop sent (zero in SafeStop and Fault).
  std::string control(Controller&, std::size_t i, double t, Vec<double, kN>& tau_Nm) {
    if (i > 0) tick();
    if (loop_.state() != LoopState::kRun && !policy_.any()) {
      const Fault f = loop_.latched_fault();
      return "firmware loop left Run at t=" + std::to_string(t) + ": " + describe(loop_.state()) +
             ", fault " + std::to_string(static_cast<int>(f)) + " (" + describe(f) + ")";
    }
    tau_Nm = loop_.last_torque_Nm().template cast<double>();
    rig_.set_external_torque(external_torque_at<kN>(external_torques_, t));
    return {};
  }

  void advance(const Vec<double, kN>&) { advance(); }
  void advance() {
    faults_.apply(static_cast<std::int64_t>(k_ - 1 - boot_ticks_), rig_, fault_bus(), injector_,
                  cfg_.loop.bus.drive_node_ids[0]);
    rig_.advance(cfg_.period_us);
  }
  Tick next_tick() const { return k_; }
  // Whether the law steps at an instant other than the tick (delay compensation with a command
  // delay), and the period in ns its run time counts.
  bool law_time_shifted() const { return predictor_.active() && predictor_.target_substeps() != 0; }
  std::uint32_t period_ns() const { return whole_period_ns(static_cast<double>(cfg_.period_us) * 1e-6); }
  std::uint64_t period_us() const { return cfg_.period_us; }

  void summarize(nlohmann::json& s) const {
    const LoopStats& st = loop_.stats();
    SimCanCounters bus;
    nlohmann::json per_bus = nlohmann::json::array();
    for (std::size_t b = 0; b < buses_.size(); ++b) {
      const SimCanBus& sb = *buses_[b];
      const SimCanCounters t = sb.totals();
      bus.frames_dropped += t.frames_dropped;
      bus.rx_overruns += t.rx_overruns;
      std::vector<int> joints;
      for (std::size_t j = 0; j < N; ++j)
        if (cfg_.bus_of_joint[j] == b) joints.push_back(static_cast<int>(j));
      // Measured: the time the wire was busy over the whole run, boot included (0 on the
      // ideal wire, bus_bitrate_bps 0).
      const double load = sb.now_us() ? 100.0 * static_cast<double>(sb.wire_busy_us()) /
                                            static_cast<double>(sb.now_us())
                                       : 0.0;
      per_bus.push_back({{"joints", joints}, {"frames_transmitted", t.frames_transmitted},
                         {"wire_busy_us", sb.wire_busy_us()}, {"load_percent", load}});
    }
    s["path"] = "firmware";
    const auto& d = predictor_.options();
    std::vector<double> command_delay_s;
    for (int j = 0; j < kN; ++j) command_delay_s.push_back(static_cast<double>(d.command_delay_s(j)));
    s["delay_compensation"] = {{"mode", describe(d.mode)},
                               {"link_age_ticks", d.link_age_ticks},
                               {"motor_age_ticks", d.motor_age_ticks},
                               {"command_delay_s", command_delay_s},
                               {"prediction_substeps", d.substeps},
                               {"horizon_substeps", predictor_.horizon_substeps()}};
    s["firmware"] = {
        {"drive_protocol", describe(cfg_.rig.drive_protocol)},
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
        {"bridged_samples", st.bridged_samples},
        {"max_bridged_age_ticks", st.max_bridged_age_ticks},
        {"link_wraps", loop_.feedback().link_wraps()},
        {"bus_frames_dropped", bus.frames_dropped},
        {"bus_rx_overruns", bus.rx_overruns},
        {"misrouted_frames", can_.misrouted_frames()},
        {"buses", per_bus},
    };
    if (faults_.any()) s["firmware"]["faults_injected"] = faults_.injected();
    // Boot by SDO: each drive's boot (cia402_boot_json.hpp).
    if (nlohmann::json boot = cia402_boot_json(drives_); !boot.is_null()) s["firmware"]["cia402_boot"] = boot;
    if (policy_.any()) {
      s["firmware"]["resumes_requested"] = policy_.resumes_requested();
      s["firmware"]["recoveries_requested"] = policy_.recoveries_requested();
      s["firmware"]["supervisor_transitions"] = loop_.supervisor().transitions();
    }
  }

  using Drives = AnyDriveBus<N>;

  // "; boot: node 2, 0x1018:02: identity mismatch (...)" for every drive whose boot by SDO
  // faulted, else empty.
  std::string boot_fault_text() const {
    std::string s;
    for (std::size_t j = 0; j < N; ++j) {
      const auto* b = drives_.cia402_boot(j);
      if (b != nullptr && b->faulted()) s += std::string("; boot: ") + protocol::canopen::format_boot_fault(b->fault()).data();
    }
    return s;
  }
  using Predictor = DelayPredictor<typename InScalar<S, Model>::type>;
  using LoopController = DelayCompensatedController<Controller, Predictor>;
  using Monitor = InteractionMonitor<typename InScalar<S, Model>::type>;
  using Loop = FirmwareLoop<LoopController, Drives, hal::CanBus, Monitor>;
  using Buses = hal::MultiCanBus<hardware_defaults::kMaxBuses>;
  Loop& loop() { return loop_; }
  HardwareRig<Model>& rig() { return rig_; }
  // The bus of joint 0, where faults are injected; bus(i) for i < bus_count().
  SimCanBus& bus() { return fault_bus(); }
  SimCanBus& bus(std::size_t i) { return *buses_.at(i); }
  std::size_t bus_count() const { return buses_.size(); }
  const Buses& buses() const { return can_; }

 private:
  static DelayOptions<S, kN> cast_delay_options(const DelayOptions<double, kN>& d) {
    DelayOptions<S, kN> o;
    o.mode = d.mode;
    o.link_age_ticks = d.link_age_ticks;
    o.motor_age_ticks = d.motor_age_ticks;
    o.command_delay_s = d.command_delay_s.template cast<S>();
    o.substeps = d.substeps;
    return o;
  }
  // The loop options in the loop's scalar (every real rounded once from the double).
  static LoopOptions<S, N> loop_options(const LoopOptions<double, N>& d) {
    if constexpr (std::is_same_v<S, double>) {
      return d;
    } else {
      return cast_loop_options<S>(d);
    }
  }
  static std::vector<std::unique_ptr<SimCanBus>> make_buses(const FirmwarePathConfig<N>& c) {
    std::vector<std::unique_ptr<SimCanBus>> b;
    for (std::size_t i = 0; i < c.bus_count; ++i) {
      SimCanBusOptions o = c.bus;
      o.seed += i;  // each wire its own loss and jitter draws; bus 0 as with one bus
      b.push_back(std::make_unique<SimCanBus>(o));
    }
    return b;
  }
  // The firmware's endpoint on each bus, attached first (before the rig's nodes, as with one bus).
  static std::array<hal::CanBus*, hardware_defaults::kMaxBuses> firmware_endpoints(
      const std::vector<std::unique_ptr<SimCanBus>>& buses) {
    std::array<hal::CanBus*, hardware_defaults::kMaxBuses> eps{};
    for (std::size_t i = 0; i < buses.size() && i < eps.size(); ++i) eps[i] = &buses[i]->attach("firmware");
    return eps;
  }
  static std::array<SimCanBus*, N> buses_of_joints(const std::vector<std::unique_ptr<SimCanBus>>& buses,
                                                   const FirmwarePathConfig<N>& c) {
    std::array<SimCanBus*, N> a{};
    for (std::size_t j = 0; j < N; ++j) a[j] = buses.at(c.bus_of_joint[j]).get();
    return a;
  }
  SimCanBus& fault_bus() { return *buses_.at(cfg_.bus_of_joint[0]); }

  FirmwarePathConfig<N> cfg_;
  std::vector<std::unique_ptr<SimCanBus>> buses_;
  Buses can_;
  HardwareRig<Model> rig_;
  SimCanEndpoint& injector_;
  FaultSchedule faults_;
  OperatorPolicy policy_;
  Drives drives_;
  Predictor predictor_;
  LoopController compensated_;
  Loop loop_;
  std::optional<Monitor> monitor_;
  std::optional<WaypointAssembler<typename Controller::T, kN>> assembler_;
  Tick k_ = 0;
  Tick boot_ticks_ = 0;
  std::vector<ExternalTorqueSpec> external_torques_;
};

}  // namespace fj::sim
