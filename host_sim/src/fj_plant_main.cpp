// fj-plant: the HIL plant emulator. The HardwareRig of host_sim (plant, SimDrives,
// SimLinkEncoders on a SimCanBus, laid out by build_firmware_path_config as fj-sim's firmware
// path and fj-controller are) paced in real time and bridged to a SocketCAN interface:
//   fj-plant --iface vcan0 --scenario NAME [--rate-hz HZ] [--duration S] [--out DIR] [--seed N]
//            [--drop-rate P] [--latency-us N] [--silence-at S --silence-for S]
//            [--reboot-drive J --reboot-at S] [--glitch-encoder J --glitch-at S [--glitch-frames N]]
//            [--no-rt] [--priority P]
// Each wake (clock_nanosleep at the control period): frames read from the socket are sent into
// the SimCanBus through one "bridge" endpoint, the rig advances by the real time elapsed (one
// period, also after an overrun: plant time then lags the wall clock), and every frame the simulated nodes sent goes out
// on the socket. The plant sits on its brake (HardwareRig::set_brake) until the controller's
// first nonzero torque command reaches an armed drive: that instant is the plant's t = 0 (the
// controller's Run start, one bus hop later) and fault times (--*-at) count from it.
// Loss and latency are the SimCanBus's seeded processes (both directions); silence is a
// SimCanBus silence window. Exits at --duration (from start; 0: never) or on SIGINT/SIGTERM,
// writing DIR/plant_trace.csv (truth) and DIR/plant_summary.json.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "fj/hal/socketcan/socket_can_bus.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/firmware_path.hpp"
#include "fj/sim/hardware_rig.hpp"
#include "fj/sim/hil/realtime_clock.hpp"
#include "fj/sim/hil/sample_stats.hpp"
#include "fj/sim/hil/stop_signal.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"

namespace {

using namespace fj::sim::hil;

struct PlantCli {
  std::string iface = "vcan0";
  double rate_hz = 0;  // 0: the scenario's period
  std::string scenario;
  double duration_s = 0;
  std::string out_dir = ".";
  std::int64_t seed = -1;  // -1: the scenario's hardware.seed
  double drop_rate = -1;   // -1: the scenario's
  int latency_us = -1;     // -1: the scenario's
  double silence_at_s = -1, silence_for_s = 0;
  int reboot_drive = -1;
  double reboot_at_s = -1;
  int glitch_encoder = -1;
  double glitch_at_s = -1;
  int glitch_frames = 1;
  bool no_rt = false;
  int priority = 80;
};

class IfaceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

template <class Model>
int run(const PlantCli& o, const fj::sim::Scenario& sc) {
  constexpr int kN = Model::kDof;
  constexpr std::size_t N = static_cast<std::size_t>(kN);
  auto cfg = fj::sim::build_firmware_path_config<N>(sc);
  if (o.seed >= 0) cfg.bus.seed = static_cast<std::uint64_t>(o.seed);
  if (o.drop_rate >= 0) cfg.bus.drop_probability = o.drop_rate;
  if (o.latency_us >= 0) cfg.bus.latency_us = static_cast<std::uint32_t>(o.latency_us);
  if (o.reboot_drive >= static_cast<int>(N) || o.glitch_encoder >= static_cast<int>(N))
    throw fj::sim::ScenarioError("--reboot-drive / --glitch-encoder: no such joint (0.." + std::to_string(N - 1) + ")");
  const std::uint64_t period_us = cfg.period_us;
  const std::int64_t period_ns = static_cast<std::int64_t>(period_us) * 1000;

  fj::sim::SimCanBus sim(cfg.bus);
  fj::sim::SimCanEndpoint& bridge = sim.attach("bridge");  // before the rig publishes
  const Model truth = fj::sim::build_model<Model>(sc.model);
  fj::sim::HardwareRig<Model> rig(sim, fj::sim::Plant<Model>(truth, fj::sim::build_plant_options<kN>(sc.plant)),
                                  fj::sim::build_initial_state<kN>(sc.initial), cfg.rig);
  if (const auto& st = rig.config_status(); !st.ok())
    throw fj::sim::ScenarioError(sc.name + ": hardware: " + st.field + ": " + fj::describe(st.error));
  rig.set_brake(true);

  fj::hal::SocketCanBus sock;
  if (const auto st = sock.open(o.iface.c_str(), {}); !st.ok()) throw IfaceError(st.what());

  // Preallocated: truth trace and timing samples for the whole run (or 10 min without --duration).
  const double horizon_s = o.duration_s > 0 ? o.duration_s : 600.0;
  const auto max_ticks = static_cast<std::size_t>(horizon_s / sc.period_s) + 16;
  fj::sim::TraceTable tr;
  tr.columns = {"t"};
  for (const char* base : {"ql", "dql", "qm", "dqm", "tau"})
    for (int i = 1; i <= kN; ++i) tr.columns.push_back(std::string(base) + "_" + std::to_string(i));
  tr.data.reserve(max_ticks * tr.columns.size());
  SampleStats period_error(max_ticks);

  fj::sim::hil::RealtimeSetup rt;
  if (!o.no_rt) rt = enter_realtime("fj-plant", o.priority);
  if (!rt.notice.empty()) std::fprintf(stderr, "%s\n", rt.notice.c_str());
  install_stop_handlers();

  std::uint64_t to_can = 0, to_can_busy = 0, to_can_error = 0, from_can = 0, into_sim_busy = 0;
  std::uint64_t overruns = 0, skipped_periods = 0;
  bool released = false;
  std::uint64_t release_us = 0;
  bool silence_done = false, reboot_done = false, glitch_done = false;
  nlohmann::json injected = nlohmann::json::array();
  auto due = [&](double at_s, bool done) {
    return !done && at_s >= 0 && released &&
           rig.now_us() >= release_us + static_cast<std::uint64_t>(std::llround(at_s * 1e6));
  };
  auto since_release_s = [&] { return static_cast<double>(rig.now_us() - release_us) * 1e-6; };
  const std::int64_t origin_ns = monotonic_ns() + period_ns;
  const auto end_tick = static_cast<std::int64_t>(std::llround(o.duration_s / sc.period_s));
  std::int64_t k = 0;
  fj::hal::CanFrame f;
  while (!stop_requested() && (o.duration_s <= 0 || k < end_tick)) {
    const std::int64_t deadline_ns = origin_ns + k * period_ns;
    while (!sleep_until_ns(deadline_ns) && !stop_requested()) {
    }
    if (stop_requested()) break;
    const std::int64_t wake_ns = monotonic_ns();
    period_error.add(wake_ns - deadline_ns);
    const std::int64_t now = (wake_ns - origin_ns) / period_ns;
    if (now > k) {
      ++overruns;
      skipped_periods += static_cast<std::uint64_t>(now - k);
    }
    // CAN -> simulated bus (ready now, delivered during this advance).
    while (sock.receive(f) == fj::hal::IoResult::kOk) {
      ++from_can;
      f.timestamp_ticks = 0;
      if (bridge.send(f) != fj::hal::IoResult::kOk) ++into_sim_busy;
    }
    if (due(o.silence_at_s, silence_done)) {
      silence_done = true;
      const auto for_us = static_cast<std::uint64_t>(std::llround(o.silence_for_s * 1e6));
      sim.silence(rig.now_us(), rig.now_us() + for_us);
      injected.push_back({{"fault", "silence"}, {"at_s", since_release_s()}, {"for_s", o.silence_for_s}});
    }
    if (due(o.reboot_at_s, reboot_done)) {
      reboot_done = true;
      rig.drive(static_cast<std::size_t>(o.reboot_drive)).reboot();
      injected.push_back({{"fault", "drive_reboot"}, {"joint", o.reboot_drive}, {"at_s", since_release_s()}});
    }
    if (due(o.glitch_at_s, glitch_done)) {
      glitch_done = true;
      rig.encoder(static_cast<std::size_t>(o.glitch_encoder)).glitch(static_cast<std::uint32_t>(o.glitch_frames));
      injected.push_back({{"fault", "encoder_glitch"}, {"joint", o.glitch_encoder}, {"frames", o.glitch_frames},
                          {"at_s", since_release_s()}});
    }
    // One period per wake, also after an overrun: the plant's time then lags the wall clock
    // (counted in skipped_periods) instead of integrating a long step on a stale torque - the
    // physics stays consistent with what the controller commanded.
    rig.advance(period_us);
    // Simulated nodes -> CAN.
    while (bridge.receive(f) == fj::hal::IoResult::kOk) {
      f.timestamp_ticks = 0;
      switch (sock.send(f)) {
        case fj::hal::IoResult::kOk: ++to_can; break;
        case fj::hal::IoResult::kBusy: ++to_can_busy; break;
        default: ++to_can_error; break;
      }
    }
    if (!released) {
      bool armed = true, torque = false;
      for (std::size_t j = 0; j < N; ++j) {
        armed = armed && rig.drive(j).armed();
        torque = torque || rig.drive(j).applied_motor_torque_Nm() != 0.0;
      }
      if (armed && torque) {
        released = true;
        release_us = rig.now_us();
        rig.set_brake(false);
      }
    }
    if (released && tr.data.size() + tr.columns.size() <= tr.data.capacity()) {
      const auto& x = rig.state();
      const auto tau = rig.applied_torque_Nm();
      tr.data.push_back(since_release_s());
      for (const auto* v : {&x.ql_rad, &x.dql_rad_s, &x.qm_rad, &x.dqm_rad_s, &tau})
        for (int i = 0; i < kN; ++i) tr.data.push_back((*v)(i));
    }
    k = now + 1;
  }

  std::filesystem::create_directories(o.out_dir);
  fj::sim::write_trace_csv(tr, o.out_dir + "/plant_trace.csv");
  std::uint64_t link_dropped = 0, drive_dropped = 0, bridge_dropped = 0;
  for (std::size_t i = 0; i < sim.endpoint_count(); ++i) {
    const auto& e = sim.endpoint(i);
    const auto d = e.counters().frames_dropped;
    if (e.name().rfind("link", 0) == 0) link_dropped += d;
    else if (e.name().rfind("drive", 0) == 0) drive_dropped += d;
    else bridge_dropped += d;
  }
  nlohmann::json s = {
      {"scenario", sc.name},
      {"iface", o.iface},
      {"released", released},
      {"released_at_s", released ? static_cast<double>(release_us) * 1e-6 : 0.0},
      {"run_s", released ? since_release_s() : 0.0},
      {"seed", cfg.bus.seed},
      {"drop_rate", cfg.bus.drop_probability},
      {"latency_us", cfg.bus.latency_us},
      {"frames_to_can", to_can},
      {"frames_to_can_busy", to_can_busy},
      {"frames_to_can_error", to_can_error},
      {"frames_from_can", from_can},
      {"frames_into_sim_busy", into_sim_busy},
      {"frames_dropped", sim.totals().frames_dropped},
      {"link_frames_dropped", link_dropped},
      {"drive_frames_dropped", drive_dropped},
      {"host_frames_dropped", bridge_dropped},
      {"socket_rx_overruns", sock.rx_overrun_count()},
      {"faults_injected", injected},
      {"overruns", overruns},
      {"skipped_periods", skipped_periods},
      {"period_error", period_error.summary_us()},
      {"sched_fifo", rt.fifo},
      {"memory_locked", rt.locked},
  };
  nlohmann::json drives = nlohmann::json::array();
  for (std::size_t j = 0; j < N; ++j) {
    const auto& c = rig.drive(j).counters();
    drives.push_back({{"watchdog_expiries", c.watchdog_expiries},
                      {"torque_commands_applied", c.torque_commands_applied},
                      {"frames_discarded_booting", c.frames_discarded_booting},
                      {"axis_state", static_cast<int>(rig.drive(j).axis_state())},
                      {"axis_error", rig.drive(j).axis_error()}});
  }
  s["drives"] = drives;
  std::ofstream js(o.out_dir + "/plant_summary.json");
  js << s.dump(2) << '\n';
  if (!js) throw std::runtime_error(o.out_dir + "/plant_summary.json: write failed");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fj-plant: the simulated arm, drives and link encoders, real time, on a CAN interface"};
  PlantCli o;
  app.add_option("--iface", o.iface, "CAN interface (vcan0, can0)");
  app.add_option("--rate-hz", o.rate_hz, "control rate [Hz] the rig publishes at (default: the scenario's)")
      ->check(CLI::PositiveNumber);
  app.add_option("--scenario", o.scenario, "scenario name or file")->required();
  app.add_option("--duration", o.duration_s, "exit after this many seconds (0: on SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--out", o.out_dir, "output directory (created)");
  app.add_option("--seed", o.seed, "seed of the loss/latency draws (default: hardware.seed)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--drop-rate", o.drop_rate, "probability that a frame is lost")->check(CLI::Range(0.0, 1.0));
  app.add_option("--latency-us", o.latency_us, "added transport latency [us]")->check(CLI::Range(0, 1000000));
  app.add_option("--silence-at", o.silence_at_s, "start of a burst of silence [s after release]")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--silence-for", o.silence_for_s, "length of the silence [s]")->check(CLI::NonNegativeNumber);
  app.add_option("--reboot-drive", o.reboot_drive, "joint whose drive reboots")->check(CLI::NonNegativeNumber);
  app.add_option("--reboot-at", o.reboot_at_s, "reboot time [s after release]")->check(CLI::NonNegativeNumber);
  app.add_option("--glitch-encoder", o.glitch_encoder, "joint whose link encoder glitches")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--glitch-at", o.glitch_at_s, "glitch time [s after release]")->check(CLI::NonNegativeNumber);
  app.add_option("--glitch-frames", o.glitch_frames, "frames of the glitch")->check(CLI::PositiveNumber);
  app.add_flag("--no-rt", o.no_rt, "do not ask for SCHED_FIFO and mlockall");
  app.add_option("--priority", o.priority, "SCHED_FIFO priority")->check(CLI::Range(1, 99));
  try {
    app.parse(argc, argv);
    if ((o.reboot_drive >= 0) != (o.reboot_at_s >= 0))
      throw CLI::ValidationError("--reboot-drive and --reboot-at go together");
    if ((o.glitch_encoder >= 0) != (o.glitch_at_s >= 0))
      throw CLI::ValidationError("--glitch-encoder and --glitch-at go together");
    if ((o.silence_at_s >= 0) != (o.silence_for_s > 0))
      throw CLI::ValidationError("--silence-at and --silence-for go together");
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "fj-plant: %s\n", e.what());
    return 2;
  }
  try {
    fj::sim::Scenario sc = fj::sim::load_scenario(fj::sim::resolve_scenario_path(o.scenario));
    if (o.rate_hz > 0) sc.period_s = 1.0 / o.rate_hz;
    if (sc.model.type == "two_link_planar_arm") return run<fj::TwoLinkPlanarArm<double>>(o, sc);
    if (sc.model.type == "one_link_arm") return run<fj::OneLinkArm<double>>(o, sc);
    throw fj::sim::ScenarioError(sc.name + ": model.type: unknown model '" + sc.model.type + "'");
  } catch (const IfaceError& e) {
    std::fprintf(stderr, "fj-plant: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fj-plant: %s\n", e.what());
    return 2;
  }
}
