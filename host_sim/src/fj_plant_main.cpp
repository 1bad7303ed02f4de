// fj-plant: the HIL plant emulator. The HardwareRig of host_sim (plant, SimDrives,
// SimLinkEncoders on a SimCanBus, laid out by build_firmware_path_config as fj-sim's firmware
// path and fj-controller are), bridged to a SocketCAN interface:
//   fj-plant --iface vcan0 --scenario NAME [--mode realtime|lockstep] [--rate-hz HZ] [--duration S]
//            [--out DIR] [--seed N] [--drop-rate P] [--latency-us N] [--silence-at S --silence-for S]
//            [--reboot-drive J --reboot-at S] [--glitch-encoder J --glitch-at S [--glitch-frames N]]
//            [--malformed-at S] [--lockstep-timeout S] [--startup-timeout S] [--no-rt] [--priority P]
// --mode realtime (default): each wake of clock_nanosleep at the control period, frames read
// from the socket go into the SimCanBus through one "bridge" endpoint, the faults due are
// applied, the rig advances one period (also after an overrun: plant time then lags the wall
// clock, counted), and every frame the simulated nodes sent goes out on the socket. The plant
// sits on its brake (HardwareRig::set_brake) until the controller's first nonzero torque command
// reaches an armed drive: that period is run tick 0, and fault times count from it.
// --mode lockstep (hil/lockstep.hpp): the plant is the clock master; it advances one period per
// controller tick, releases the brake on the tick the controller reports Run (as fj-sim's
// firmware path does), and a controller that does not answer within --lockstep-timeout ends the
// run with exit 3. A command that never arrives is never waited for twice: the report of tick k
// closes tick k, whatever commands came before it (none: the drives keep their last command
// until their watchdog, as on a real bus).
// Faults: the scenario's `faults` section (fault_schedule.hpp), each --*-at option replacing its
// entry. Loss and latency are the SimCanBus's seeded processes (both directions). Exits at
// --duration (realtime; 0: never), on the controller's BYE (lockstep) or on SIGINT/SIGTERM,
// writing DIR/plant_trace.csv (truth: tick, t, state, applied torque, energy) and
// DIR/plant_summary.json. Exit 1: the interface cannot be opened; 2: bad options or scenario;
// 3: lockstep broke (the controller stopped answering, a report out of order).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "fj/hal/socketcan/socket_can_bus.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/fault_schedule.hpp"
#include "fj/sim/firmware_path.hpp"
#include "fj/sim/hardware_rig.hpp"
#include "fj/sim/waypoint_sender.hpp"
#include "fj/sim/hil/lockstep.hpp"
#include "fj/sim/hil/realtime_clock.hpp"
#include "fj/sim/hil/scenario_controller.hpp"
#include "fj/sim/hil/sample_stats.hpp"
#include "fj/sim/hil/stop_signal.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/trace_stream.hpp"

namespace {

using namespace fj::sim::hil;
namespace hil = fj::sim::hil;

struct PlantCli {
  std::string iface = "vcan0";
  double rate_hz = 0;  // 0: the scenario's period
  std::string scenario;
  double duration_s = 0;
  double expected_run_s = 0;  // lockstep: the run's length (resident memory sampled at 10 %)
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
  double malformed_at_s = -1;
  bool no_rt = false;
  int priority = 80;
  std::string mode = "realtime";
  double lockstep_timeout_s = fj::sim::hil::kDefaultLockstepTimeout_ms / 1000.0;
  double startup_timeout_s = 60;
  long crash_after_ticks = -1;  // test hook (lockstep): _exit(9) after this tick's report
};

class IfaceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The plant side of one HIL run: the rig on its simulated bus, bridged to the socket, the
// faults of the scenario (overridden by the command line), the truth trace and the counters.
template <class Model>
struct PlantSide {
  static constexpr int kN = Model::kDof;
  static constexpr std::size_t N = static_cast<std::size_t>(kN);

  // The buses as fj-sim's firmware path builds them (FirmwarePath): one SimCanBus per bus of
  // hardware.bus_of_joint, bus i seeded seed + i; on each, the bridge (fj-sim's "firmware"
  // endpoint) attached first, then the rig's nodes, then the injector on joint 0's bus, then
  // the planner on the planner's bus.
  PlantSide(const fj::sim::Scenario& sc, const fj::sim::FirmwarePathConfig<N>& cfg, const Model& truth,
            std::size_t max_rows)
      : sims(make_sims(cfg)),
        bridges(attach_bridges(sims)),  // before the rig publishes; fj-sim's "firmware" endpoints
        rig(buses_of_joints(sims, cfg), fj::sim::Plant<Model>(truth, fj::sim::build_plant_options<kN>(sc.plant)),
            fj::sim::build_initial_state<kN>(sc.initial), cfg.rig),
        sim(*sims.at(cfg.bus_of_joint[0])),
        injector(sim.attach("injector")),  // after the rig, as in fj-sim's firmware path
        faults(sc.faults, sc.period_s) {
    if (const auto& st = rig.config_status(); !st.ok())
      throw fj::sim::ScenarioError(sc.name + ": hardware: " + st.field + ": " + fj::describe(st.error));
    sim.set_receive_enabled(injector, false);
    // A streamed trajectory: the plant's bus carries the planner too, on its own endpoint after
    // the injector, as in fj-sim's firmware path (FirmwarePath), so the waypoints reach the
    // controller over the socket at the same ticks.
    if (sc.trajectory.stream_period_s > 0) {
      fj::StreamOptions<double> so;
      so.sample_period_s = sc.trajectory.stream_period_s;
      so.lookahead_samples = sc.trajectory.stream_lookahead_samples;
      fj::sim::SimCanBus& planner_bus = *sims.at(cfg.planner_bus);
      fj::sim::SimCanEndpoint& planner = planner_bus.attach("planner");
      planner_bus.set_receive_enabled(planner, false);
      stream.emplace(fj::sim::build_trajectory<double, kN>(sc.trajectory), so);
      stream->to_bus(planner, cfg.loop.bus.waypoint_node_id);
    }
    rig.set_brake(true);
    tr.columns = {"tick", "t"};
    for (const char* base : {"ql", "dql", "qm", "dqm", "tau"})
      for (int i = 1; i <= kN; ++i) tr.columns.push_back(std::string(base) + "_" + std::to_string(i));
    tr.columns.push_back("energy_J");
    (void)max_rows;
    row.reserve(tr.columns.size());
  }
  // The truth trace goes to `path` row by row (bounded memory at any run length).
  void stream_to(const std::string& path) { writer.open(path, tr.columns); }

  static std::vector<std::unique_ptr<fj::sim::SimCanBus>> make_sims(const fj::sim::FirmwarePathConfig<N>& c) {
    std::vector<std::unique_ptr<fj::sim::SimCanBus>> b;
    for (std::size_t i = 0; i < c.bus_count; ++i) {
      fj::sim::SimCanBusOptions o = c.bus;
      o.seed += i;  // as FirmwarePath::make_buses
      b.push_back(std::make_unique<fj::sim::SimCanBus>(o));
    }
    return b;
  }
  static std::vector<fj::sim::SimCanEndpoint*> attach_bridges(const std::vector<std::unique_ptr<fj::sim::SimCanBus>>& b) {
    std::vector<fj::sim::SimCanEndpoint*> e;
    for (const auto& bus : b) e.push_back(&bus->attach("bridge"));
    return e;
  }
  static std::array<fj::sim::SimCanBus*, N> buses_of_joints(const std::vector<std::unique_ptr<fj::sim::SimCanBus>>& b,
                                                             const fj::sim::FirmwarePathConfig<N>& c) {
    std::array<fj::sim::SimCanBus*, N> a{};
    for (std::size_t j = 0; j < N; ++j) a[j] = b.at(c.bus_of_joint[j]).get();
    return a;
  }
  std::size_t bus_count() const { return sims.size(); }
  std::uint64_t frames_dropped() const {
    std::uint64_t d = 0;
    for (const auto& b : sims) d += b->totals().frames_dropped;
    return d;
  }

  // Socket of bus `b` -> simulated bus b, at the rig's current time.
  void into_sim(std::size_t b, fj::hal::CanFrame f) {
    ++from_can;
    f.timestamp_ticks = 0;
    if (bridges[b]->send(f) != fj::hal::IoResult::kOk) ++into_sim_busy;
  }
  // Simulated nodes -> socket (every frame delivered to the bridge so far), then `marker` if
  // given, kBatchFrames per sendmmsg() (one system call a period instead of one a frame). A
  // frame the kernel refuses is lost with the rest of its batch, all counted as busy or as
  // errors by the refusal's errno (on vcan the queue never fills). true: the marker went out.
  bool to_socket(std::size_t b, fj::hal::SocketCanBus& sock, const fj::hal::CanFrame* marker = nullptr) {
    std::array<fj::hal::CanFrame, fj::hal::SocketCanBus::kBatchFrames> out;
    std::size_t n = 0;
    bool marker_sent = marker == nullptr;
    auto flush = [&](bool with_marker) {
      const std::size_t sent = sock.send_batch(std::span<const fj::hal::CanFrame>(out.data(), n));
      const std::size_t frames = with_marker ? n - 1 : n;
      to_can += std::min(sent, frames);
      if (sent < frames) {
        const bool error = sock.stats().last_errno != EAGAIN && sock.stats().last_errno != ENOBUFS;
        (error ? to_can_error : to_can_busy) += frames - sent;
      }
      if (with_marker && sent == n) marker_sent = true;
      n = 0;
    };
    fj::hal::CanFrame f;
    while (bridges[b]->receive(f) == fj::hal::IoResult::kOk) {
      f.timestamp_ticks = 0;
      if (!fj::hal::is_well_formed(f) || f.is_error()) {  // the socket would refuse it: count it
        ++to_can_error;                                    // here, not stop the batch with it
        continue;
      }
      out[n++] = f;
      if (n == out.size()) flush(false);
    }
    if (marker != nullptr) {
      if (n == out.size()) flush(false);
      out[n++] = *marker;
      flush(true);
    } else if (n > 0) {
      flush(false);
    }
    return marker_sent;
  }
  // One row of truth: tick, time since release, the state and the drives' applied torque.
  void record(std::int64_t tick, double t_s) {
    const auto& x = rig.state();
    const auto tau = rig.applied_torque_Nm();
    row.clear();
    row.push_back(static_cast<double>(tick));
    row.push_back(t_s);
    for (const auto* v : {&x.ql_rad, &x.dql_rad_s, &x.qm_rad, &x.dqm_rad_s, &tau})
      for (int i = 0; i < kN; ++i) row.push_back((*v)(i));
    row.push_back(rig.plant().energy_J(x));
    writer.row(row.data());
    rss.tick(static_cast<std::size_t>(++rows - 1));
  }
  void release() {
    released = true;
    rig.set_brake(false);
  }
  // The planner's waypoints due by run tick `run_tick` (before boot: the first two, as fj-sim
  // sends them before its loop's first tick).
  void stream_until(std::int64_t run_tick, double period_s) {
    if (stream) stream->send_until(static_cast<double>(run_tick) * period_s);
  }
  void stream_first() {
    if (stream) stream->send_until(stream->period_s);
  }
  void apply_faults(std::int64_t run_tick, std::uint8_t malformed_node) {
    faults.apply(run_tick, rig, sim, injector, malformed_node);
  }

  std::vector<std::unique_ptr<fj::sim::SimCanBus>> sims;
  std::vector<fj::sim::SimCanEndpoint*> bridges;
  fj::sim::HardwareRig<Model> rig;
  fj::sim::SimCanBus& sim;  // joint 0's bus, where faults are injected (FirmwarePath::bus())
  fj::sim::SimCanEndpoint& injector;
  fj::sim::FaultSchedule faults;
  std::optional<fj::sim::WaypointSender<kN>> stream;
  fj::sim::TraceTable tr;  // the columns
  fj::sim::TraceWriter writer;
  std::vector<double> row;
  std::size_t rows = 0;
  fj::sim::ResidentMemorySamples rss{0};
  std::uint64_t to_can = 0, to_can_busy = 0, to_can_error = 0, from_can = 0, into_sim_busy = 0;
  bool released = false;
};

// The scenario's faults with the command line's overrides.
fj::sim::FaultSpec faults_from(const PlantCli& o, fj::sim::FaultSpec f) {
  if (o.silence_at_s >= 0) {
    f.silence_at_s = o.silence_at_s;
    f.silence_for_s = o.silence_for_s;
  }
  if (o.reboot_drive >= 0) {
    f.reboot_drive = o.reboot_drive;
    f.reboot_at_s = o.reboot_at_s;
  }
  if (o.glitch_encoder >= 0) {
    f.glitch_encoder = o.glitch_encoder;
    f.glitch_at_s = o.glitch_at_s;
    f.glitch_frames = o.glitch_frames;
  }
  if (o.malformed_at_s >= 0) f.malformed_at_s = o.malformed_at_s;
  return f;
}

struct LoopResult {
  std::uint64_t overruns = 0, skipped_periods = 0, ticks = 0, release_tick = 0;
  std::string lockstep_error;
  bool controller_said_bye = false;
  std::uint64_t frames_dropped_in_run = 0;  // lockstep: up to the advance after the last tick
};

// Real time: one period per wake of clock_nanosleep; frames bridged both ways each wake.
template <class Model>
LoopResult run_realtime(const PlantCli& o, const fj::sim::Scenario& sc, std::uint64_t period_us, std::uint8_t node0,
                        PlantSide<Model>& p, std::span<fj::hal::SocketCanBus> socks, SampleStats& period_error) {
  constexpr std::size_t N = PlantSide<Model>::N;
  LoopResult r;
  const std::int64_t period_ns = static_cast<std::int64_t>(period_us) * 1000;
  const std::int64_t origin_ns = monotonic_ns() + period_ns;
  const auto end_tick = static_cast<std::int64_t>(std::llround(o.duration_s / sc.period_s));
  std::int64_t k = 0, run_tick = 0;
  fj::hal::CanFrame f;
  p.stream_first();
  while (!stop_requested() && (o.duration_s <= 0 || k < end_tick)) {
    const std::int64_t deadline_ns = origin_ns + k * period_ns;
    while (!sleep_until_ns(deadline_ns) && !stop_requested()) {
    }
    if (stop_requested()) break;
    const std::int64_t wake_ns = monotonic_ns();
    period_error.add(wake_ns - deadline_ns);
    const std::int64_t now = (wake_ns - origin_ns) / period_ns;
    if (now > k) {
      ++r.overruns;
      r.skipped_periods += static_cast<std::uint64_t>(now - k);
    }
    if (p.released) p.stream_until(run_tick, sc.period_s);
    // CAN -> simulated buses (ready now, delivered during this advance).
    for (std::size_t b = 0; b < socks.size(); ++b)
      while (socks[b].receive(f) == fj::hal::IoResult::kOk) p.into_sim(b, f);
    if (p.released) p.apply_faults(run_tick++, node0);
    // One period per wake, also after an overrun: the plant's time then lags the wall clock
    // (counted in skipped_periods) instead of integrating a long step on a stale torque - the
    // physics stays consistent with what the controller commanded.
    p.rig.advance(period_us);
    for (std::size_t b = 0; b < socks.size(); ++b) p.to_socket(b, socks[b]);
    if (!p.released) {
      bool armed = true, torque = false;
      for (std::size_t j = 0; j < N; ++j) {
        armed = armed && p.rig.drive_armed(j);
        torque = torque || p.rig.applied_torque_Nm()(static_cast<Eigen::Index>(j)) != 0.0;
      }
      if (armed && torque) {
        p.release();
        r.release_tick = static_cast<std::uint64_t>(now);
      }
    }
    if (p.released) p.record(now, static_cast<double>(run_tick) * sc.period_s);
    k = now + 1;
    ++r.ticks;
  }
  // Stopped: the frames still queued (the controller's parting zero torque and idle) go in, and
  // the drives act on them, so the summary counts every frame and shows the state they were left in.
  for (std::size_t b = 0; b < socks.size(); ++b)
    while (socks[b].receive(f) == fj::hal::IoResult::kOk) p.into_sim(b, f);
  for (int i = 0; i < 20; ++i) p.rig.advance(period_us);
  return r;
}

// Lockstep (hil/lockstep.hpp): wait for READY, then per period: frames out, SYNC(k), read up to
// the controller's report of tick k (its commands go onto the simulated bus), faults, advance.
template <class Model>
LoopResult run_lockstep(const PlantCli& o, const fj::sim::Scenario& sc, std::uint64_t period_us, std::uint8_t node0,
                        PlantSide<Model>& p, std::span<fj::hal::SocketCanBus> socks, std::size_t max_ticks) {
  fj::hal::SocketCanBus& sock = socks[0];  // bus 0: the clock (SYNC), READY and the reports that count
  LoopResult r;
  const int timeout_ms = static_cast<int>(std::llround(o.lockstep_timeout_s * 1000));
  const int startup_ms = static_cast<int>(std::llround(o.startup_timeout_s * 1000));
  auto ignore = [](const fj::hal::CanFrame&) {};
  fj::hal::CanFrame m;
  for (;;) {  // READY: the controller is listening
    const WaitResult w = read_until(sock, kReportId, startup_ms, m, ignore);
    if (w == WaitResult::kStopped) return r;
    if (w != WaitResult::kMarker) {
      r.lockstep_error = std::string("no READY from fj-controller within --startup-timeout: ") + hil::describe(w);
      return r;
    }
    const auto rep = decode_report(m);
    if (rep && rep->kind == ReportKind::kReady) break;
    if (rep && rep->kind == ReportKind::kBye) {  // stopped (SIGINT) before it was ready
      r.controller_said_bye = true;
      return r;
    }
  }
  auto into_sim = [&](const fj::hal::CanFrame& f) { p.into_sim(0, f); };
  std::int64_t release_tick = 0;
  p.stream_first();
  for (std::uint64_t k = 0; k < max_ticks; ++k) {
    if (p.released) p.stream_until(static_cast<std::int64_t>(k) - release_tick, sc.period_s);
    const fj::hal::CanFrame sync = encode_sync(k);
    // Every other bus's frames end with SYNC(k) too (a marker there); bus 0's, the clock, last.
    for (std::size_t b = socks.size(); b-- > 0;) {
      if (!p.to_socket(b, socks[b], &sync)) {
        r.lockstep_error = "SYNC(" + std::to_string(k) + ") could not be sent on bus " + std::to_string(b);
        return r;
      }
    }
    std::optional<Report> rep;
    for (;;) {
      const WaitResult w = read_until(sock, kReportId, timeout_ms, m, into_sim);
      if (w == WaitResult::kStopped) return r;
      if (w != WaitResult::kMarker) {
        r.lockstep_error = "waiting for the report of tick " + std::to_string(k) + ": " + hil::describe(w) +
                           (w == WaitResult::kTimeout ? " (fj-controller stopped answering)" : "");
        return r;
      }
      rep = decode_report(m);
      if (!rep) {
        r.lockstep_error = "tick " + std::to_string(k) + ": malformed report frame";
        return r;
      }
      if (rep->kind != ReportKind::kReady) break;  // a READY still in flight: ignore
    }
    // A BYE may name the tick before k: the controller was stopped while waiting for SYNC(k).
    if (rep->kind != ReportKind::kBye && rep->tick != static_cast<std::uint32_t>(k)) {
      r.lockstep_error = "report for tick " + std::to_string(rep->tick) + " while at tick " + std::to_string(k);
      return r;
    }
    // Every other bus: the tick's commands there, up to the same report.
    for (std::size_t b = 1; b < socks.size(); ++b) {
      auto into_bus = [&](const fj::hal::CanFrame& f) { p.into_sim(b, f); };
      fj::hal::CanFrame mb;
      const WaitResult w = read_until(socks[b], kReportId, timeout_ms, mb, into_bus);
      if (w == WaitResult::kStopped) return r;
      const auto rb = w == WaitResult::kMarker ? decode_report(mb) : std::nullopt;
      if (!rb || rb->tick != rep->tick || rb->kind != rep->kind) {
        r.lockstep_error = "tick " + std::to_string(k) + ": bus " + std::to_string(b) + ": " +
                           (w != WaitResult::kMarker ? std::string(hil::describe(w)) : std::string("a report unlike bus 0's"));
        return r;
      }
    }
    r.ticks = k + 1;
    // A crash as the controller sees it: no further SYNC (hil_dead_plant).
    if (o.crash_after_ticks >= 0 && k >= static_cast<std::uint64_t>(o.crash_after_ticks)) std::_Exit(9);
    if (!p.released && rep->state == fj::LoopState::kRun) {
      p.release();
      release_tick = static_cast<std::int64_t>(k);
      r.release_tick = k;
    }
    const std::int64_t run_tick = static_cast<std::int64_t>(k) - release_tick;
    if (p.released) p.record(static_cast<std::int64_t>(k), static_cast<double>(run_tick) * sc.period_s);
    if (p.released) p.apply_faults(run_tick, node0);
    p.rig.advance(period_us);
    if (rep->kind == ReportKind::kBye) {
      // Counted as fj-sim counts its run; then the drives act on the parting frames (zero
      // torque, idle) within a few periods.
      r.frames_dropped_in_run = p.frames_dropped();
      for (int i = 0; i < 20; ++i) p.rig.advance(period_us);
      r.controller_said_bye = true;
      return r;
    }
  }
  r.lockstep_error = "no BYE from fj-controller within " + std::to_string(max_ticks) + " ticks";
  return r;
}

template <class Model>
int run(const PlantCli& o, const fj::sim::Scenario& sc_in, const Model& truth) {
  constexpr std::size_t N = PlantSide<Model>::N;
  fj::sim::Scenario sc = sc_in;
  sc.faults = faults_from(o, sc.faults);
  auto cfg = fj::sim::build_firmware_path_config<N>(sc);
  if (o.seed >= 0) cfg.bus.seed = static_cast<std::uint64_t>(o.seed);
  if (o.drop_rate >= 0) cfg.bus.drop_probability = o.drop_rate;
  if (o.latency_us >= 0) cfg.bus.latency_us = static_cast<std::uint32_t>(o.latency_us);
  if (sc.faults.reboot_drive >= static_cast<int>(N) || sc.faults.glitch_encoder >= static_cast<int>(N))
    throw fj::sim::ScenarioError("--reboot-drive / --glitch-encoder: no such joint (0.." + std::to_string(N - 1) + ")");
  const bool lockstep = o.mode == "lockstep";
  if (lockstep)
    if (const std::string why = check_lockstep_layout(cfg.rig.layout, cfg.rig.drive_protocol); !why.empty())
      throw fj::sim::ScenarioError(why);

  // Preallocated: timing samples for the whole run (or 10 min without --duration); the lockstep
  // loop's bound: --expected-run-s plus 60 s for boot (fj-controller's --boot-timeout, 5 s by
  // default) and the parting ticks.
  const double horizon_s = o.expected_run_s > 0 ? o.expected_run_s + 60.0 : o.duration_s > 0 ? o.duration_s : 600.0;
  const auto max_ticks = static_cast<std::size_t>(horizon_s / sc.period_s) + 16;
  PlantSide<Model> p(sc, cfg, truth, max_ticks);
  SampleStats period_error(lockstep ? 0 : max_ticks);
  std::filesystem::create_directories(o.out_dir);
  const std::string trace_part = o.out_dir + "/plant_trace.csv.part";
  p.stream_to(trace_part);
  // RSS at 10 % of the run (its rows) and at the end.
  const double rss_run_s = o.expected_run_s > 0 ? o.expected_run_s : o.duration_s > 0 ? o.duration_s : sc.duration_s;
  p.rss = fj::sim::ResidentMemorySamples(static_cast<std::size_t>(std::llround(rss_run_s / sc.period_s)));

  const std::vector<std::string> ifaces = split_interfaces(o.iface);
  if (const std::string why = check_interfaces(sc.name, cfg.bus_count, ifaces); !why.empty())
    throw fj::sim::ScenarioError(why);
  fj::hal::SocketCanOptions so;
  so.fd_frames = cfg.rig.link_encoders[0].can_fd;  // hardware.link_encoder_frames: can_fd
  std::array<fj::hal::SocketCanBus, fj::sim::hardware_defaults::kMaxBuses> sock_array;
  const std::span<fj::hal::SocketCanBus> socks(sock_array.data(), cfg.bus_count);
  for (std::size_t b = 0; b < cfg.bus_count; ++b)
    if (const auto st = socks[b].open(ifaces[b].c_str(), so); !st.ok()) throw IfaceError(st.what());

  fj::sim::hil::RealtimeSetup rt;
  if (!o.no_rt) rt = enter_realtime("fj-plant", o.priority);
  if (!rt.notice.empty()) std::fprintf(stderr, "%s\n", rt.notice.c_str());
  install_stop_handlers();

  const std::uint8_t node0 = cfg.rig.layout.drive_node_ids[0];
  const LoopResult r = lockstep ? run_lockstep(o, sc, cfg.period_us, node0, p, socks, max_ticks)
                                : run_realtime(o, sc, cfg.period_us, node0, p, socks, period_error);

  p.writer.close();
  std::filesystem::rename(trace_part, o.out_dir + "/plant_trace.csv");
  p.rss.finish();
  std::uint64_t link_dropped = 0, drive_dropped = 0, bridge_dropped = 0;
  std::uint64_t socket_rx_overruns = 0;
  for (std::size_t b = 0; b < p.bus_count(); ++b) {
    socket_rx_overruns += socks[b].rx_overrun_count();
    for (std::size_t i = 0; i < p.sims[b]->endpoint_count(); ++i) {
      const auto& e = p.sims[b]->endpoint(i);
      const auto d = e.counters().frames_dropped;
      if (e.name().rfind("link", 0) == 0) link_dropped += d;
      else if (e.name().rfind("drive", 0) == 0) drive_dropped += d;
      else bridge_dropped += d;
    }
  }
  const double run_s = p.released ? static_cast<double>(r.ticks - r.release_tick) * sc.period_s : 0.0;
  nlohmann::json s = {
      {"scenario", sc.name},
      {"mode", o.mode},
      {"iface", o.iface},
      {"released", p.released},
      {"release_tick", r.release_tick},
      {"ticks", r.ticks},
      {"run_s", run_s},
      {"seed", cfg.bus.seed},
      {"drop_rate", cfg.bus.drop_probability},
      {"latency_us", cfg.bus.latency_us},
      {"frames_to_can", p.to_can},
      {"frames_to_can_busy", p.to_can_busy},
      {"frames_to_can_error", p.to_can_error},
      {"frames_from_can", p.from_can},
      {"frames_into_sim_busy", p.into_sim_busy},
      {"frames_dropped", p.frames_dropped()},
      {"buses", p.bus_count()},
      {"link_frames_dropped", link_dropped},
      {"drive_frames_dropped", drive_dropped},
      {"host_frames_dropped", bridge_dropped},
      {"socket_rx_overruns", socket_rx_overruns},
      {"faults_injected", p.faults.injected()},
      {"trace_rows", p.rows},
      {"resident_memory", p.rss.json()},
      {"sched_fifo", rt.fifo},
      {"memory_locked", rt.locked},
  };
  if (lockstep) {
    s["lockstep_error"] = r.lockstep_error;
    s["controller_said_bye"] = r.controller_said_bye;
    s["frames_dropped_in_run"] = r.frames_dropped_in_run;
  } else {
    s["overruns"] = r.overruns;
    s["skipped_periods"] = r.skipped_periods;
    s["period_error"] = period_error.summary_us();
  }
  nlohmann::json drives = nlohmann::json::array();
  for (std::size_t j = 0; j < N; ++j) {
    if (cfg.rig.drive_protocol == fj::sim::DriveProtocol::kCia402) {
      const auto& d = p.rig.cia402_drive(j);
      const auto& c = d.counters();
      drives.push_back({{"rpdo_timeouts", c.rpdo_timeouts},
                        {"torque_commands_applied", c.torque_commands_applied},
                        {"frames_discarded_booting", c.frames_discarded_booting},
                        {"cia402_state", fj::protocol::cia402::describe(d.state())},
                        {"error_code", d.error_code()}});
      continue;
    }
    const auto& c = p.rig.drive(j).counters();
    drives.push_back({{"watchdog_expiries", c.watchdog_expiries},
                      {"torque_commands_applied", c.torque_commands_applied},
                      {"frames_discarded_booting", c.frames_discarded_booting},
                      {"axis_state", static_cast<int>(p.rig.drive(j).axis_state())},
                      {"axis_error", p.rig.drive(j).axis_error()}});
  }
  s["drives"] = drives;
  std::ofstream js(o.out_dir + "/plant_summary.json");
  js << s.dump(2) << '\n';
  if (!js) throw std::runtime_error(o.out_dir + "/plant_summary.json: write failed");
  if (!r.lockstep_error.empty()) {
    std::fprintf(stderr, "fj-plant: lockstep: %s\n", r.lockstep_error.c_str());
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fj-plant: the simulated arm, drives and link encoders, real time, on a CAN interface"};
  PlantCli o;
  app.add_option("--iface", o.iface,
                 "CAN interface (vcan0, can0); several buses (hardware.bus_of_joint): one per bus, "
                 "comma-separated, in bus order (vcan0,vcan1,vcan2,vcan3)");
  app.add_option("--rate-hz", o.rate_hz, "control rate [Hz] the rig publishes at (default: the scenario's)")
      ->check(CLI::PositiveNumber);
  app.add_option("--scenario", o.scenario, "scenario name or file")->required();
  app.add_option("--expected-run-s", o.expected_run_s,
                 "lockstep: the run's length [s] (fj-hil passes it), for the resident-memory sample at 10 % "
                 "(default: --duration, else the scenario's duration_s)")
      ->check(CLI::PositiveNumber);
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
  app.add_option("--malformed-at", o.malformed_at_s, "send one malformed frame [s after release]")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--mode", o.mode, "realtime: paced by CLOCK_MONOTONIC; lockstep: clock master, one period per controller tick")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  app.add_option("--lockstep-timeout", o.lockstep_timeout_s,
                 "lockstep: longest wait for the controller's report of a tick [s] (wall time)")
      ->check(CLI::PositiveNumber);
  app.add_option("--startup-timeout", o.startup_timeout_s, "lockstep: longest wait for the controller's READY [s] (default 60)")
      ->check(CLI::PositiveNumber);
  app.add_option("--crash-after-ticks", o.crash_after_ticks,
                 "test hook (lockstep): exit 9 at once after this tick's report (no further SYNC)")
      ->check(CLI::NonNegativeNumber);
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
    return with_scenario_model(sc, [&](const auto& truth) { return run(o, sc, truth); });
  } catch (const IfaceError& e) {
    std::fprintf(stderr, "fj-plant: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fj-plant: %s\n", e.what());
    return 2;
  }
}
