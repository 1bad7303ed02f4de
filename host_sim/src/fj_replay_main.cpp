// fj-replay: feeds a recorded `candump -L` log through the firmware loop offline.
//   fj-replay --log FILE.log --scenario NAME [--rate-hz HZ] [--out DIR] [--auto-recover S]
// The loop (controller from the scenario, behind its delay compensation; options from
// build_firmware_path_config; as fj-controller) ticks at the scenario period from the first
// frame's time: tick k at t0 + k T receives every frame logged at or before that time, in timestamp order. Commands a
// host sends to the drives (the recorded controller's own frames, which its socket never
// received: see sent_by_host; either drive protocol, as the scenario says) are not fed; what the loop sends
// goes nowhere. The replay ends with the log. Writes DIR/trace.csv and DIR/summary.json as
// fj-controller does (path "replay"; "replay" has the frame counts). Exit 2 on bad input.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>

#include "fj/loop/firmware_loop.hpp"
#include "fj/protocol/cia402.hpp"
#include "fj/sim/any_drive_bus.hpp"
#include "fj/sim/firmware_path.hpp"
#include "fj/sim/hil/candump_log.hpp"
#include "fj/sim/hil/compensated_law.hpp"
#include "fj/sim/hil/measured_trace.hpp"
#include "fj/sim/hil/replay_bus.hpp"
#include "fj/sim/hil/scenario_controller.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "hil/loop_tools.hpp"

namespace {

using namespace fj::sim::hil;

struct ReplayCli {
  std::string log;
  std::string scenario;
  double rate_hz = 0;  // 0: the scenario's period
  std::string out_dir = ".";
  double auto_recover_s = 0;
};

// A frame the recorded controller itself sent (its socket never received it), so not fed.
// CANSimple: Estop, Set_Axis_State, Set_Input_Torque, Clear_Errors to a drive node. CiA 402:
// NMT, SYNC and each drive's RPDO1 (the firmware is NMT master and SYNC producer).
template <std::size_t N>
bool sent_by_host(const fj::hal::CanFrame& f, const fj::protocol::BusLayout<N>& layout,
                  fj::sim::DriveProtocol drives) {
  if (f.is_extended() || f.is_error()) return false;
  const auto& nodes = layout.drive_node_ids;
  if (drives == fj::sim::DriveProtocol::kCia402) {
    namespace co = fj::protocol::cia402;
    if (f.id == co::kCobIdNmt || f.id == co::kCobIdSync) return true;
    return std::any_of(nodes.begin(), nodes.end(), [&](std::uint8_t n) { return f.id == co::cob_id_rpdo1(n); });
  }
  const auto node = static_cast<std::uint8_t>(f.id >> 5);
  const std::uint32_t cmd = f.id & 0x1F;
  const bool drive = std::find(nodes.begin(), nodes.end(), node) != nodes.end();
  return drive && (cmd == 0x02 || cmd == 0x07 || cmd == 0x0E || cmd == 0x18);
}

template <class Model, class Controller>
int run(const ReplayCli& o, const fj::sim::Scenario& sc, const Model& truth, Controller& ctrl,
        fj::StreamedReference<double, Controller::N>* stream) {
  constexpr std::size_t N = static_cast<std::size_t>(Controller::N);
  const auto cfg = fj::sim::build_firmware_path_config<N>(sc);
  const CandumpLog log = read_candump_log(o.log);
  std::vector<LoggedFrame> fed;
  fed.reserve(log.frames.size());
  std::size_t host_frames = 0;
  for (const auto& f : log.frames) {
    if (sent_by_host(f.frame, cfg.loop.bus, cfg.rig.drive_protocol)) ++host_frames;
    else fed.push_back(f);
  }
  std::stable_sort(fed.begin(), fed.end(), [](const LoggedFrame& a, const LoggedFrame& b) { return a.time_us < b.time_us; });
  if (fed.empty()) throw std::runtime_error(o.log + ": no frames to replay");
  const std::int64_t origin_us = fed.front().time_us;
  const std::int64_t span_us = fed.back().time_us - origin_us;
  const auto period_us = static_cast<std::int64_t>(cfg.period_us);
  const auto ticks = static_cast<std::size_t>(span_us / period_us) + 1;
  const auto recover_ticks = static_cast<fj::Tick>(std::llround(o.auto_recover_s / sc.period_s));

  ReplayBus bus(fed, origin_us);
  auto drives = fj::sim::AnyDriveBus<N>::for_rig(cfg.rig);
  // The law behind the scenario's delay compensation, as in fj-controller and fj-sim.
  fj::sim::hil::CompensatedLaw<Model, Controller> law(sc, truth, ctrl, cfg.delay);
  fj::FirmwareLoop<typename decltype(law)::Controller, decltype(drives)> loop(cfg.loop, law.controller(), drives, bus);
  law.attach(loop);
  const std::uint32_t law_period_ns = fj::whole_period_ns(static_cast<double>(cfg.period_us) * 1e-6);
  std::optional<fj::WaypointAssembler<double, Controller::N>> waypoints;  // a streamed reference
  if (stream != nullptr) {
    waypoints.emplace(*stream);
    loop.take_waypoints(*waypoints);
  }
  MeasuredTrace<Controller> trace(ticks + 1);
  bool have_run = false, diverged = false;
  fj::Tick first_run = 0, fault_since = 0;
  bool in_fault = false;
  std::uint64_t recoveries = 0;
  std::string reason;
  for (fj::Tick k = 0; k < ticks; ++k) {
    bus.advance_to(static_cast<std::int64_t>(k) * period_us);
    const double k_before = static_cast<double>(ctrl.k_status().k);
    const auto before = loop.stats().run_ticks;
    loop.tick(k);
    if (loop.stats().run_ticks > before) {
      if (!have_run) {
        have_run = true;
        first_run = k;
      }
      const fj::Tick row = k - first_run;
      if (law.law_time_shifted()) {  // the reference at the row's tick, as fj-controller's trace
        const fj::Vec<double, Controller::N> q_ld =
            ctrl.trajectory().sample(fj::RunTime<double>::of_ticks(row, law_period_ns)).q_rad;
        trace.record(static_cast<double>(row) * sc.period_s, loop, ctrl, k_before, &q_ld);
      } else {
        trace.record(static_cast<double>(row) * sc.period_s, loop, ctrl, k_before);
      }
      if (trace.last_abs_error_rad() > sc.divergence_threshold_rad) {
        diverged = true;
        reason = "measured link error above divergence_threshold_rad";
        break;
      }
    }
    if (loop.state() == fj::LoopState::kFault) {
      if (!in_fault) fault_since = k;
      in_fault = true;
      if (recover_ticks > 0 && k - fault_since >= recover_ticks) {
        loop.request_recovery();
        ++recoveries;
        fault_since = k;
      }
    } else {
      in_fault = false;
    }
  }
  if (!have_run) reason = "the loop did not reach Run during the log";

  std::filesystem::create_directories(o.out_dir);
  fj::sim::write_trace_csv(trace.table(), o.out_dir + "/trace.csv");
  nlohmann::json s = trace.summary(sc, ctrl, "replay", diverged, reason);
  nlohmann::json lj = loop_counters_json(loop);
  lj["run_start_tick"] = have_run ? first_run : 0;
  lj["recoveries_requested"] = recoveries;
  s["loop"] = lj;
  s["delay_compensation"] = law.summary_json();
  s["replay"] = {{"log", o.log},
                 {"log_frames", log.frames.size()},
                 {"frames_fed", bus.frames_fed()},
                 {"host_frames_not_fed", host_frames},
                 {"fd_frames_skipped", log.fd_frames_skipped},
                 {"log_span_s", static_cast<double>(span_us) * 1e-6},
                 {"loop_frames_discarded", bus.frames_sent()}};
  s["summary_version"] = 1;
  std::ofstream js(o.out_dir + "/summary.json");
  js << s.dump(2) << '\n';
  if (!js) throw std::runtime_error(o.out_dir + "/summary.json: write failed");
  return 0;
}

}  // namespace

// The tool's main (src/hil/fj_replay_entry.cpp); compiled in src/loop_tools.cpp.
int fj_replay_tool(int argc, char** argv) {
  CLI::App app{"fj-replay: a candump -L log through the firmware loop, offline"};
  ReplayCli o;
  app.add_option("--log", o.log, "candump -L log")->required()->check(CLI::ExistingFile);
  app.add_option("--scenario", o.scenario, "scenario name or file")->required();
  app.add_option("--rate-hz", o.rate_hz, "loop rate [Hz] of the recorded run (default: the scenario's)")
      ->check(CLI::PositiveNumber);
  app.add_option("--out", o.out_dir, "output directory (created)");
  app.add_option("--auto-recover", o.auto_recover_s, "as fj-controller's --auto-recover [s]")
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "fj-replay: %s\n", e.what());
    return 2;
  }
  try {
    fj::sim::Scenario sc = fj::sim::load_scenario(fj::sim::resolve_scenario_path(o.scenario));
    if (o.rate_hz > 0) sc.period_s = 1.0 / o.rate_hz;
    sc.path = "replay";
    return with_scenario_controller(sc, [&](const auto& truth, auto& ctrl, auto* stream) {
      return run(o, sc, truth, ctrl, stream);
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fj-replay: %s\n", e.what());
    return 2;
  }
}
