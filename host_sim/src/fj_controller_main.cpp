// fj-controller: the firmware loop on Linux, on a SocketCAN interface, at a fixed rate.
//   fj-controller --iface vcan0[,vcan1,...] [--rate-hz 1000] --scenario NAME [--duration S] [--out DIR]
//                 [--no-rt] [--priority P] [--auto-recover S] [--boot-timeout S]
//                 [--max-missed-ticks N] [--mode realtime|lockstep] [--lockstep-timeout S]
//                 [--boot-table FILE.json]
// The controller comes from the scenario, the loop options and bus layout from
// build_firmware_path_config (the same mapping fj-sim's firmware path and fj-plant use), and
// the law runs behind the scenario's hardware.delay_compensation as there (hil/compensated_law.hpp).
// --mode realtime (default): the loop wakes with clock_nanosleep(CLOCK_MONOTONIC,
// TIMER_ABSTIME) at origin + k T; a late wake runs the tick of the period it is in (whole periods
// are skipped and counted; the loop sees the tick number jump).
// --mode lockstep (hil/lockstep.hpp): no time source but fj-plant's SYNC frames: tick k is the
// k-th SYNC; after each tick a TICK_DONE report; every wait bounded by --lockstep-timeout.
// --duration counts from the first entry into Run. Writes DIR/trace.csv (measured: what the
// loop decoded from CAN) and DIR/summary.json (fj-sim's keys, path "hil-realtime" or
// "hil-lockstep", plus "loop" statistics). SIGINT/SIGTERM: zero torque and Set_Axis_State idle
// (CiA 402 drives: disable voltage)
// to every drive, files written, exit 0. Exit 1: the interface cannot be opened; 2: bad options
// or scenario; 3 (lockstep): the plant stopped answering, or the lockstep protocol broke.
#include <CLI/CLI.hpp>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fj/hal/multi_can_bus.hpp"
#include "fj/hal/socketcan/socket_can_bus.hpp"
#include "fj/loop/firmware_loop.hpp"
#include "fj/sim/any_drive_bus.hpp"
#include "fj/sim/canopen_boot_table_file.hpp"
#include "fj/sim/firmware_path.hpp"
#include "fj/sim/hil/compensated_law.hpp"
#include "fj/sim/operator_policy.hpp"
#include "fj/sim/trace_stream.hpp"
#include "fj/sim/waypoint_sender.hpp"
#include "fj/sim/hil/controller_filters.hpp"
#include "fj/sim/hil/lockstep.hpp"
#include "fj/sim/hil/measured_trace.hpp"
#include "fj/sim/hil/realtime_clock.hpp"
#include "fj/sim/hil/sample_stats.hpp"
#include "fj/sim/hil/scenario_controller.hpp"
#include "fj/sim/hil/stop_signal.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "hil/loop_tools.hpp"

namespace {

using namespace fj::sim::hil;
namespace hil = fj::sim::hil;

struct ControllerCli {
  std::string iface = "vcan0";
  double rate_hz = 0;  // 0: the scenario's period
  std::string scenario;
  double duration_s = 0;  // 0: the scenario's
  std::string out_dir = ".";
  bool no_rt = false;
  int priority = 80;
  double auto_recover_s = 0;  // 0: never request recovery
  double boot_timeout_s = 5;
  int max_missed_ticks = -1;  // -1: LoopOptions' default
  std::string mode = "realtime";
  double lockstep_timeout_s = hil::kDefaultLockstepTimeout_ms / 1000.0;
  double startup_timeout_s = 60;  // lockstep: READY repeated until the plant answers
  bool exit_on_stop = false;      // end the run at the first SafeStop or Fault
  long crash_after_ticks = -1;    // test hook: _exit(9) after this tick, before its report
  std::string boot_table;         // CiA 402: boot by SDO from fj-canopen-config's table (JSON)
};

class IfaceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

template <class Model, class Controller>
int run(const ControllerCli& o, const fj::sim::Scenario& sc, const Model& truth, Controller& ctrl,
        fj::StreamedReference<double, Controller::N>* stream) {
  constexpr std::size_t N = static_cast<std::size_t>(Controller::N);
  auto cfg = fj::sim::build_firmware_path_config<N>(sc);
  if (o.max_missed_ticks >= 0) cfg.loop.max_missed_ticks = static_cast<std::uint32_t>(o.max_missed_ticks);
  // --boot-table: the drives are configured by SDO from the file fj-canopen-config wrote (one
  // table per drive node), not from the scenario's default tables.
  if (!o.boot_table.empty()) {
    if (cfg.rig.drive_protocol != fj::sim::DriveProtocol::kCia402)
      throw fj::sim::ScenarioError(sc.name + ": --boot-table needs hardware.drive_protocol: cia402");
    cfg.rig.cia402_boot_tables = fj::sim::read_boot_table_file<N>(o.boot_table, cfg.rig.layout.drive_node_ids);
    cfg.rig.cia402_boot_timeouts = fj::sim::cia402_boot_timeouts(cfg.period_us, cfg.rig);
    cfg.rig.cia402_sdo_boot = true;
  }
  const bool lockstep = o.mode == "lockstep";
  if (lockstep)
    if (const std::string why = check_lockstep_layout(cfg.loop.bus, cfg.rig.drive_protocol); !why.empty())
      throw fj::sim::ScenarioError(why);
  const std::vector<std::string> ifaces = split_interfaces(o.iface);
  if (const std::string why = check_interfaces(sc.name, cfg.bus_count, ifaces); !why.empty())
    throw fj::sim::ScenarioError(why);
  const std::size_t buses = cfg.bus_count;
  const std::int64_t period_ns = static_cast<std::int64_t>(cfg.period_us) * 1000;
  const auto duration_ticks = static_cast<fj::Tick>(std::llround(sc.duration_s / sc.period_s));
  const auto boot_ticks = static_cast<fj::Tick>(std::llround(o.boot_timeout_s / sc.period_s));
  const auto recover_ticks = static_cast<fj::Tick>(std::llround(o.auto_recover_s / sc.period_s));
  const int timeout_ms = static_cast<int>(std::llround(o.lockstep_timeout_s * 1000));

  std::vector<fj::hal::CanIdFilter> all_filters = controller_filters<N>(cfg.loop.bus, cfg.rig.drive_protocol);
  if (stream != nullptr) all_filters.push_back(waypoint_filter(cfg.loop.bus));
  if (lockstep) all_filters.push_back(fj::hal::CanIdFilter{kSyncId, 0x7FF, false});
  const std::int64_t origin_ns = monotonic_ns() + 10 * period_ns;
  fj::hal::SocketCanOptions so;
  so.filters = all_filters;
  so.tick_period_ns = static_cast<std::uint32_t>(period_ns);
  so.tick_origin_ns = origin_ns;
  so.fd_frames = cfg.rig.link_encoders[0].can_fd;  // hardware.link_encoder_frames: can_fd
  // One socket per bus (hardware.bus_of_joint), composed as fj-sim's firmware path composes its
  // SimCanBuses: one hal::MultiCanBus that routes each drive's frames to its bus.
  constexpr std::size_t kMaxBuses = fj::sim::hardware_defaults::kMaxBuses;
  std::array<fj::hal::SocketCanBus, kMaxBuses> sockets;
  std::array<std::optional<LockstepCanBus>, kMaxBuses> stepped_buses;
  std::array<fj::hal::CanBus*, kMaxBuses> loop_buses{};
  for (std::size_t b = 0; b < buses; ++b) {
    if (const auto st = sockets[b].open(ifaces[b].c_str(), so); !st.ok()) throw IfaceError(st.what());
    stepped_buses[b].emplace(sockets[b]);
    loop_buses[b] = lockstep ? static_cast<fj::hal::CanBus*>(&*stepped_buses[b]) : &sockets[b];
  }
  LockstepCanBus& stepped = *stepped_buses[0];  // bus 0: its SYNC is the clock
  fj::hal::MultiCanBus<kMaxBuses> bus(loop_buses);

  auto drives = fj::sim::AnyDriveBus<N>::for_rig(cfg.rig);
  fj::hal::route_drives(bus, drives, cfg.bus_of_joint);
  if (const fj::ConfigStatus st = bus.config_status(); !st.ok())
    throw fj::sim::ScenarioError(sc.name + ": hardware." + st.field + ": " + describe(st.error));
  // Every other bus: its SYNC(k) ends period k's frames there (the tick was set by bus 0's).
  auto sync_other_buses = [&](int wait_ms) -> WaitResult {
    for (std::size_t b = 1; b < buses; ++b) {
      const WaitResult w = stepped_buses[b]->wait_for_sync(wait_ms);
      if (w != WaitResult::kMarker) return w;
      if (stepped_buses[b]->tick() != stepped.tick()) return WaitResult::kBadMarker;
    }
    return WaitResult::kMarker;
  };
  // The tick's frames and REPORT on every bus, bus 0 last (the plant reads bus 0's first).
  auto report_all = [&](fj::LoopState state, ReportKind kind) {
    for (std::size_t b = buses; b-- > 0;) (void)stepped_buses[b]->send_report(state, kind);
  };
  // The law behind the scenario's delay compensation, as fj-sim's firmware path runs it.
  fj::sim::hil::CompensatedLaw<Model, Controller> law(sc, truth, ctrl, cfg.delay);
  fj::FirmwareLoop<typename decltype(law)::Controller, decltype(drives)> loop(cfg.loop, law.controller(), drives, bus);
  law.attach(loop);
  // The run time a trace row's reference is sampled at (FirmwarePath::period_ns).
  const std::uint32_t law_period_ns = fj::whole_period_ns(static_cast<double>(cfg.period_us) * 1e-6);
  // A streamed reference comes over the bus: the waypoint frames of the scenario's planner.
  std::optional<fj::WaypointAssembler<double, Controller::N>> waypoints;
  if (stream != nullptr) {
    waypoints.emplace(*stream);
    loop.take_waypoints(*waypoints);
  }
  if (!loop.config_status().ok())
    throw fj::sim::ScenarioError(sc.name + ": " + loop.config_status().field + ": " +
                                 describe(loop.config_status().error));

  // Everything the tick path touches is allocated here.
  const std::size_t max_ticks = static_cast<std::size_t>(boot_ticks + duration_ticks) + 16;
  // The trace goes to DIR/trace.csv row by row (bounded memory); renamed from .part at the end.
  MeasuredTrace<Controller> trace(0);
  std::filesystem::create_directories(o.out_dir);
  const std::string trace_part = o.out_dir + "/trace.csv.part";
  trace.stream_to(trace_part, sc.period_s);
  SampleStats period_error(lockstep ? 0 : max_ticks), exec_time(max_ticks);
  // The scenario's operator (operator_policy.hpp): the same requests on the same ticks as
  // fj-sim's firmware path; with one, every tick from the first entry into Run is a trace row.
  fj::sim::OperatorPolicy policy(sc.operator_policy, sc.period_s);
  fj::sim::ResidentMemorySamples rss(static_cast<std::size_t>(duration_ticks));

  fj::sim::hil::RealtimeSetup rt;
  if (o.no_rt) {
    rt.notice = "fj-controller: notice: --no-rt: normal scheduling, memory not locked";
  } else {
    rt = enter_realtime("fj-controller", o.priority);
  }
  if (!rt.notice.empty()) std::fprintf(stderr, "%s\n", rt.notice.c_str());
  install_stop_handlers();

  bool diverged = false;
  std::string reason;
  bool have_run = false;
  fj::Tick first_run = 0, end_tick = boot_ticks, fault_since = 0;
  bool in_fault = false, awaiting_run = false;
  fj::LoopState last_state = fj::LoopState::kBoot;
  std::uint64_t overrun_events = 0, skipped_periods = 0, recoveries_requested = 0, faults_seen = 0;
  nlohmann::json fault_log = nlohmann::json::array();
  fj::Tick k = 0;
  bool interrupted = false;
  std::string lockstep_error;

  // Lockstep start-up: READY every 100 ms until the plant's first frame (then SYNC(0)) arrives.
  if (lockstep) {
    WaitResult w = WaitResult::kTimeout;
    const int tries = std::max(1, static_cast<int>(std::llround(o.startup_timeout_s * 10)));
    for (int i = 0; i < tries && w == WaitResult::kTimeout; ++i) {
      (void)stepped.send_report(fj::LoopState::kBoot, ReportKind::kReady);
      w = stepped.wait_for_sync(100);
    }
    if (w == WaitResult::kMarker) w = sync_other_buses(timeout_ms);
    if (w == WaitResult::kStopped) interrupted = true;
    else if (w != WaitResult::kMarker)
      lockstep_error = std::string("no SYNC(0) from fj-plant within --startup-timeout: ") + hil::describe(w);
  }

  while (!interrupted && lockstep_error.empty()) {
    fj::Tick now = k;
    if (lockstep) {
      if (k > 0) {
        WaitResult w = stepped.wait_for_sync(timeout_ms);
        if (w == WaitResult::kMarker) w = sync_other_buses(timeout_ms);
        if (w == WaitResult::kStopped) {
          interrupted = true;
          break;
        }
        if (w != WaitResult::kMarker) {
          lockstep_error = "waiting for SYNC(" + std::to_string(k) + "): " + hil::describe(w) +
                           (w == WaitResult::kTimeout ? " (fj-plant stopped answering)" : "");
          break;
        }
      }
      now = stepped.tick();
    } else {
      const std::int64_t deadline_ns = origin_ns + static_cast<std::int64_t>(k) * period_ns;
      while (!sleep_until_ns(deadline_ns) && !stop_requested()) {
      }
      if (stop_requested()) {
        interrupted = true;
        break;
      }
      const std::int64_t wake_ns = monotonic_ns();
      period_error.add(wake_ns - deadline_ns);
      // The period the wake falls in; later than k after an overrun (whole periods skipped).
      now = static_cast<fj::Tick>((wake_ns - origin_ns) / period_ns);
      if (now > k) {
        ++overrun_events;
        skipped_periods += now - k;
      }
    }
    const std::int64_t tick_start_ns = monotonic_ns();
    const double k_before = static_cast<double>(ctrl.k_status().k);
    const auto run_ticks_before = loop.stats().run_ticks;
    const fj::Tick run_start_before = loop.run_start_tick();
    loop.tick(now);
    // A run (re)started this tick (every entry into Run restarts the run): log the return to Run,
    // also when the same tick left it again (a fault found on the restarted run's first
    // measurement).
    if (awaiting_run && loop.run_start_tick() != run_start_before) {
      awaiting_run = false;
      if (fault_log.size() < 16)
        fault_log.push_back({{"t_s", static_cast<double>(now - first_run) * sc.period_s}, {"tick", now}, {"state", "Run"}, {"fault", 0}});
    }
    const bool ran = loop.stats().run_ticks > run_ticks_before;
    if (ran && !have_run) {
      have_run = true;
      first_run = now;
      end_tick = now + duration_ticks;
    }
    if (have_run && policy.any()) policy.after_tick(now, loop);
    if (have_run) rss.tick(static_cast<std::size_t>(now - first_run));
    if (ran || (have_run && policy.any())) {
      const fj::Tick row = now - first_run;
      if (law.law_time_shifted()) {
        const fj::Vec<double, Controller::N> q_ld =
            ctrl.trajectory().sample(fj::RunTime<double>::of_ticks(row, law_period_ns)).q_rad;
        trace.record(static_cast<double>(row) * sc.period_s, loop, ctrl, k_before, &q_ld);
      } else {
        trace.record(static_cast<double>(row) * sc.period_s, loop, ctrl, k_before);
      }
      if (trace.last_abs_error_rad() > sc.divergence_threshold_rad) {
        diverged = true;
        reason = "measured link error above divergence_threshold_rad";
      }
    }
    const fj::LoopState state = loop.state();
    const bool stopped = state == fj::LoopState::kFault || state == fj::LoopState::kSafeStop;
    if (stopped && (!in_fault || state != last_state)) {  // entered SafeStop / Fault, or escalated
      if (!in_fault) fault_since = now;
      if (state == fj::LoopState::kFault) fault_since = now;
      in_fault = true;
      ++faults_seen;
      if (fault_log.size() < 16)  // bounded; a rare event, not per tick
        fault_log.push_back({{"t_s", have_run ? static_cast<double>(now - first_run) * sc.period_s : 0.0},
                             {"tick", now},
                             {"state", describe(state)},
                             {"fault", static_cast<int>(loop.latched_fault())}});
    }
    if (stopped) awaiting_run = true;  // the next run start (logged above) is a return to Run
    if (!stopped) in_fault = false;
    last_state = state;
    if (recover_ticks > 0 && state == fj::LoopState::kFault && now - fault_since >= recover_ticks) {
      loop.request_recovery();
      ++recoveries_requested;
      fault_since = now;  // ask again after another interval if the first did not take
    }
    exec_time.add(monotonic_ns() - tick_start_ns);
    // A crash as the plant sees it: no report, no parting frames, no files (hil_dead_controller).
    if (o.crash_after_ticks >= 0 && now >= static_cast<fj::Tick>(o.crash_after_ticks)) std::_Exit(9);
    const bool last = diverged || now + 1 >= end_tick || (o.exit_on_stop && stopped);
    if (lockstep && !last) report_all(state, ReportKind::kTickDone);
    if (last) break;
    k = now + 1;
  }
  if (!have_run && !interrupted && lockstep_error.empty()) reason = "the loop did not reach Run within --boot-timeout";

  // Leave the drives safe: zero torque, then idle (CiA 402: disable voltage with zero torque,
  // applied at a SYNC), twice: a lost frame is not fatal; after the last tick's commands.
  // Each drive's frames on its own bus; the CiA 402 SYNC on every bus.
  if (lockstep)
    for (std::size_t b = 0; b < buses; ++b) (void)stepped_buses[b]->flush();
  namespace co = fj::protocol::cia402;
  for (int rep = 0; rep < 2; ++rep) {
    for (std::size_t j = 0; j < N; ++j) {
      const std::uint8_t node = cfg.loop.bus.drive_node_ids[j];
      fj::hal::SocketCanBus& own = sockets[cfg.bus_of_joint[j]];
      if (cfg.rig.drive_protocol == fj::sim::DriveProtocol::kCia402) {
        (void)own.send(co::encode_rpdo1(node, {co::kControlwordDisableVoltage, 0}));
        continue;
      }
      if (const auto f = fj::protocol::odrive::encode_set_input_torque(node, 0.0f)) (void)own.send(*f);
      (void)own.send(fj::protocol::odrive::encode_set_axis_state(node, fj::protocol::odrive::AxisState::kIdle));
    }
    if (cfg.rig.drive_protocol == fj::sim::DriveProtocol::kCia402)
      for (std::size_t b = 0; b < buses; ++b) (void)sockets[b].send(*co::encode_sync());
  }
  if (lockstep) report_all(loop.state(), ReportKind::kBye);

  trace.close();
  std::filesystem::rename(trace_part, o.out_dir + "/trace.csv");
  rss.finish();
  nlohmann::json s = trace.summary(sc, ctrl, lockstep ? "hil-lockstep" : "hil-realtime", diverged, reason);
  nlohmann::json lj = loop_counters_json(loop);
  lj["mode"] = o.mode;
  lj["iface"] = o.iface;
  lj["rate_hz"] = 1.0 / sc.period_s;
  lj["sched_fifo"] = rt.fifo;
  lj["memory_locked"] = rt.locked;
  if (!lockstep) {
    lj["period_error"] = period_error.summary_us();
    lj["overruns"] = overrun_events;
    lj["skipped_periods"] = skipped_periods;
  } else {
    std::uint64_t jumps = 0, ring_overruns = 0, deferred = 0;
    for (std::size_t b = 0; b < buses; ++b) {
      jumps += stepped_buses[b]->sync_counter_jumps();
      ring_overruns += stepped_buses[b]->ring_overruns();
      deferred += stepped_buses[b]->deferred_send_failures();
    }
    lj["sync_counter_jumps"] = jumps;
    lj["lockstep_ring_overruns"] = ring_overruns;
    lj["lockstep_deferred_send_failures"] = deferred;
    lj["lockstep_error"] = lockstep_error;
  }
  lj["execution_time"] = exec_time.summary_us();
  // Over every bus's socket.
  std::uint64_t dropped = 0, sent = 0, received = 0, busy = 0, send_errors = 0, receive_errors = 0;
  for (std::size_t b = 0; b < buses; ++b) {
    dropped += sockets[b].rx_overrun_count();
    sent += sockets[b].stats().frames_sent;
    received += sockets[b].stats().frames_received;
    busy += sockets[b].stats().send_busy;
    send_errors += sockets[b].stats().send_errors;
    receive_errors += sockets[b].stats().receive_errors;
  }
  lj["buses"] = buses;
  lj["misrouted_frames"] = bus.misrouted_frames();
  lj["frames_dropped"] = dropped;
  lj["socket_frames_sent"] = sent;
  lj["socket_frames_received"] = received;
  lj["socket_send_busy"] = busy;
  lj["socket_send_errors"] = send_errors;
  lj["socket_receive_errors"] = receive_errors;
  lj["run_start_tick"] = have_run ? first_run : 0;
  lj["faults"] = fault_log;
  lj["faults_seen"] = faults_seen;
  lj["recoveries_requested"] = recoveries_requested + policy.recoveries_requested();
  lj["resumes_requested"] = policy.resumes_requested();
  lj["supervisor_transitions"] = loop.supervisor().transitions();
  lj["resident_memory"] = rss.json();
  lj["interrupted"] = interrupted;
  s["loop"] = lj;
  s["delay_compensation"] = law.summary_json();
  if (waypoints) {
    s["stream"] = fj::sim::stream_summary(*stream, sc.trajectory.stream_period_s, &*waypoints);
    s["stream"]["over_bus"] = true;
  }
  s["summary_version"] = 1;
  std::ofstream js(o.out_dir + "/summary.json");
  js << s.dump(2) << '\n';
  if (!js) throw std::runtime_error(o.out_dir + "/summary.json: write failed");
  if (!lockstep_error.empty()) {
    std::fprintf(stderr, "fj-controller: lockstep: %s\n", lockstep_error.c_str());
    return 3;
  }
  return 0;
}

}  // namespace

// The tool's main (src/hil/fj_controller_entry.cpp); compiled in src/loop_tools.cpp.
int fj_controller_tool(int argc, char** argv) {
  CLI::App app{"fj-controller: the firmware loop on a SocketCAN interface at a fixed rate"};
  ControllerCli o;
  app.add_option("--iface", o.iface,
                 "CAN interface (vcan0, can0); several buses (hardware.bus_of_joint): one per bus, "
                 "comma-separated, in bus order (vcan0,vcan1,vcan2,vcan3)");
  app.add_option("--rate-hz", o.rate_hz, "loop rate [Hz] (default: the scenario's 1/period_s)")
      ->check(CLI::PositiveNumber);
  app.add_option("--scenario", o.scenario, "scenario name or file")->required();
  app.add_option("--duration", o.duration_s, "seconds of Run (from the first entry into Run)")
      ->check(CLI::PositiveNumber);
  app.add_option("--out", o.out_dir, "output directory (created)");
  app.add_flag("--no-rt", o.no_rt, "do not ask for SCHED_FIFO and mlockall");
  app.add_option("--priority", o.priority, "SCHED_FIFO priority")->check(CLI::Range(1, 99));
  app.add_option("--auto-recover", o.auto_recover_s,
                 "call request_recovery() once a Fault has lasted this long [s] (0: never)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-missed-ticks", o.max_missed_ticks,
                 "periods a single overrun may skip before SafeStop 201 (default 2; raise it only "
                 "where the scheduler cannot hold the period, e.g. in the UML guest)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--mode", o.mode, "realtime: paced by CLOCK_MONOTONIC; lockstep: one tick per SYNC from fj-plant")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  app.add_option("--lockstep-timeout", o.lockstep_timeout_s,
                 "lockstep: longest wait for a SYNC before giving up [s] (wall time)")
      ->check(CLI::PositiveNumber);
  app.add_option("--startup-timeout", o.startup_timeout_s,
                 "lockstep: how long to announce READY before the plant answers [s] (wall time, default 60)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--exit-on-stop", o.exit_on_stop, "end the run when the loop enters SafeStop or Fault");
  app.add_option("--crash-after-ticks", o.crash_after_ticks,
                 "test hook: exit 9 at once after this tick (no report, no parting frames)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--boot-table", o.boot_table,
                 "CiA 402: configure the drives by SDO at boot from this table (fj-canopen-config --out "
                 "FILE.json) instead of the scenario's default tables");
  app.add_option("--boot-timeout", o.boot_timeout_s, "give up if Run is not reached within [s]")
      ->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "fj-controller: %s\n", e.what());
    return 2;
  }
  try {
    fj::sim::Scenario sc = fj::sim::load_scenario(fj::sim::resolve_scenario_path(o.scenario));
    if (o.duration_s > 0) sc.duration_s = o.duration_s;
    if (o.rate_hz > 0) sc.period_s = 1.0 / o.rate_hz;
    sc.path = "hil-" + o.mode;
    return with_scenario_controller(sc, [&](const auto& truth, auto& ctrl, auto* stream) {
      return run(o, sc, truth, ctrl, stream);
    });
  } catch (const IfaceError& e) {
    std::fprintf(stderr, "fj-controller: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fj-controller: %s\n", e.what());
    return 2;
  }
}
