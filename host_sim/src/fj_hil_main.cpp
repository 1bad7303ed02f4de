// fj-hil: one HIL scenario end to end. Starts fj-plant and fj-controller (from fj-hil's own
// directory) on a CAN interface, waits for both with bounded waits, and writes DIR/trace.csv and
// DIR/summary.json in fj-sim's formats:
//   fj-hil --scenario NAME|FILE [--duration S] --out DIR [--mode lockstep|realtime]
//          [--interface IF] [--interrupt-after S | --interrupt-after-ticks N] [--lockstep-timeout S]
//          [--startup-timeout S] [--no-rt]
//          [--controller-option ARG]... [--plant-option ARG]...
// lockstep (default): the trace is fj-sim's, tick for tick: the plant's truth (ql, dql, qm, dqm,
//   energy_J) joined by tick number with the controller's own values (qld, qmd, tau, sl, sm, k);
//   el = ql - qld as fj-sim computes it. summary.json: "path": "hil-lockstep", fj-sim's metrics
//   over that trace, a "firmware" object with fj-sim's firmware-path keys, the controller's
//   "loop" and the "plant" summary.
// realtime: the trace is what the controller measured (its own trace.csv); "path": "hil-realtime".
// The tools' own files stay in DIR/controller/ and DIR/plant/, their stderr in DIR/*.log.
// --interrupt-after S: SIGINT to fj-controller S seconds (wall) after it started;
// --interrupt-after-ticks N (lockstep): once its REPORTs on the bus show N ticks of Run. The
// tools start with SIGINT/SIGTERM blocked until their handlers are in place. In real time the
// controller starts once fj-hil has seen the plant's first frame on the bus.
// Exit 0 when both tools exited 0 and the files were written; 1 otherwise (the reason on stderr
// and in summary.json's "hil_error"); 2 for bad options.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fj/hal/socketcan/socket_can_bus.hpp"
#include "fj/loop/supervisor.hpp"
#include "fj/sim/hil/lockstep.hpp"
#include "fj/sim/hil/realtime_clock.hpp"
#include "fj/sim/hil/stop_signal.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/trace_stream.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using fj::sim::hil::monotonic_ns;

struct HilCli {
  std::string scenario;
  double duration_s = 0;
  std::string out_dir;
  std::string mode = "lockstep";
  std::string iface;  // empty: vcan0, or vcan0..vcan<B-1> for a scenario on B buses
  double interrupt_after_s = 0;
  long interrupt_after_ticks = 0;
  double startup_timeout_s = 60;
  double lockstep_timeout_s = fj::sim::hil::kDefaultLockstepTimeout_ms / 1000.0;
  bool no_rt = false;
  std::vector<std::string> controller_options, plant_options;
};

struct Child {
  pid_t pid = -1;
  int status = 0;
  bool done = false;
  int exit_code() const { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }
};

Child spawn(const std::string& exe, const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  // The child starts with SIGINT and SIGTERM blocked; its install_stop_handlers() unblocks them,
  // so a signal sent before it is ready is handled, not fatal.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t both;
  sigemptyset(&both);
  sigaddset(&both, SIGINT);
  sigaddset(&both, SIGTERM);
  posix_spawnattr_setsigmask(&attr, &both);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
  Child c;
  const int rc = posix_spawn(&c.pid, exe.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + exe + ": " + std::strerror(rc));
  return c;
}

bool reap(Child& c) {
  if (c.done) return true;
  if (::waitpid(c.pid, &c.status, WNOHANG) == c.pid) c.done = true;
  return c.done;
}

// Waits until `c` exits or `deadline_ns` passes; then SIGTERM, and SIGKILL after 2 s more.
void wait_or_stop(Child& c, std::int64_t deadline_ns) {
  while (!reap(c) && monotonic_ns() < deadline_ns) ::usleep(10'000);
  if (reap(c)) return;
  ::kill(c.pid, SIGTERM);
  const std::int64_t kill_at = monotonic_ns() + 2'000'000'000;
  while (!reap(c) && monotonic_ns() < kill_at) ::usleep(10'000);
  if (!reap(c)) {
    ::kill(c.pid, SIGKILL);
    ::waitpid(c.pid, &c.status, 0);
    c.done = true;
  }
}

nlohmann::json load_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": missing");
  return nlohmann::json::parse(in);
}

// fj-sim's trace from the plant's truth and the controller's values, joined by tick, as a
// streaming merge: both files are read row by row and the joined rows written as they are made
// (bounded memory at any run length). Returns the joined rows' tracking metrics (exact:
// StreamingTrackingMetrics) and row count.
struct MergedTrace {
  std::size_t rows = 0;
  fj::sim::TrackingMetrics metrics;
};
MergedTrace merge_lockstep(const std::string& ctl_path, const std::string& plant_path, const std::string& out_path,
                           int n, double period_s, std::uint64_t run_start_tick) {
  auto names = [&](const char* base) {
    std::vector<std::string> v;
    for (int i = 1; i <= n; ++i) v.push_back(std::string(base) + "_" + std::to_string(i));
    return v;
  };
  std::vector<std::string> columns = {"t"};
  for (const char* base : {"qld", "ql", "dql", "qm", "dqm", "qmd", "tau", "sl", "sm"})
    for (auto& c : names(base)) columns.push_back(c);
  columns.push_back("k");
  for (auto& c : names("el")) columns.push_back(c);
  columns.push_back("energy_J");
  fj::sim::TraceReader ctl(ctl_path), plant(plant_path);
  // Per output column: where its value comes from (plant column, controller column, or el_j =
  // plant ql_j - controller qld_j).
  struct Source {
    int from_plant = -1, from_ctl = -1;
  };
  std::vector<Source> src(columns.size());
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const std::string& col = columns[c];
    if (col.rfind("ql_", 0) == 0 || col.rfind("dql_", 0) == 0 || col.rfind("qm_", 0) == 0 ||
        col.rfind("dqm_", 0) == 0 || col == "energy_J") {
      src[c].from_plant = static_cast<int>(plant.column(col));
    } else if (col.rfind("el_", 0) == 0) {
      src[c].from_plant = static_cast<int>(plant.column("ql_" + col.substr(3)));
      src[c].from_ctl = static_cast<int>(ctl.column("qld_" + col.substr(3)));
    } else {
      src[c].from_ctl = static_cast<int>(ctl.column(col));
    }
  }
  const std::size_t c_t = ctl.column("t"), p_tick = plant.column("tick");
  std::size_t c_el = 0, c_tau = 0;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (columns[c] == "el_1") c_el = c;
    if (columns[c] == "tau_1") c_tau = c;
  }
  fj::sim::TraceWriter out;
  out.open(out_path, columns);
  fj::sim::StreamingTrackingMetrics metrics(n, period_s, fj::sim::kTrackingWindow_s, 0, c_el, c_tau);
  std::vector<double> row(columns.size());
  bool have_plant = plant.next();
  std::int64_t plant_tick = have_plant ? static_cast<std::int64_t>(plant.row()[p_tick]) : 0;
  auto advance_plant = [&] {
    const std::int64_t before = plant_tick;
    have_plant = plant.next();
    if (!have_plant) return;
    plant_tick = static_cast<std::int64_t>(plant.row()[p_tick]);
    if (plant_tick != before + 1) throw std::runtime_error("plant trace: ticks are not consecutive");
  };
  while (have_plant && ctl.next()) {
    const std::int64_t tick = static_cast<std::int64_t>(run_start_tick) + std::llround(ctl.row()[c_t] / period_s);
    if (tick < plant_tick) break;  // before the plant's first row: nothing to join
    while (have_plant && plant_tick < tick) advance_plant();
    if (!have_plant) break;  // the plant stopped first
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const Source& sc = src[c];
      if (sc.from_plant >= 0 && sc.from_ctl >= 0) {
        row[c] = plant.row()[static_cast<std::size_t>(sc.from_plant)] - ctl.row()[static_cast<std::size_t>(sc.from_ctl)];
      } else if (sc.from_plant >= 0) {
        row[c] = plant.row()[static_cast<std::size_t>(sc.from_plant)];
      } else {
        row[c] = ctl.row()[static_cast<std::size_t>(sc.from_ctl)];
      }
    }
    out.row(row.data());
    metrics.add(row.data());
  }
  out.close();
  return {out.rows(), metrics.result()};
}

int run(const HilCli& o) {
  fj::sim::Scenario sc = fj::sim::load_scenario(fj::sim::resolve_scenario_path(o.scenario));
  const std::string scenario_path = fs::absolute(fj::sim::resolve_scenario_path(o.scenario)).string();
  if (o.duration_s > 0) sc.duration_s = o.duration_s;
  const fs::path bin = fs::read_symlink("/proc/self/exe").parent_path();
  const std::string out = fs::absolute(o.out_dir).string();
  fs::create_directories(out);
  const bool lockstep = o.mode == "lockstep";
  // One interface per bus of hardware.bus_of_joint (bus 0 first: the one fj-hil watches).
  std::string iface = o.iface;
  if (iface.empty()) {
    double last_bus = 0;
    for (const double b : sc.hardware.bus_of_joint) last_bus = std::max(last_bus, b);
    for (int b = 0; b <= static_cast<int>(last_bus); ++b) iface += (b ? ",vcan" : "vcan") + std::to_string(b);
  }
  const std::string watch_iface = fj::sim::hil::split_interfaces(iface).front();

  std::vector<std::string> common = {"--iface", iface, "--scenario", scenario_path, "--mode", o.mode};
  if (o.no_rt) common.push_back("--no-rt");
  auto with = [&](std::vector<std::string> v, std::initializer_list<std::string> more) {
    v.insert(v.end(), more);
    return v;
  };
  const std::string timeout = std::to_string(o.lockstep_timeout_s);
  std::vector<std::string> ctl_args = with(common, {"--out", out + "/controller", "--duration", std::to_string(sc.duration_s)});
  std::vector<std::string> plant_args = with(common, {"--out", out + "/plant"});
  ctl_args.insert(ctl_args.end(), o.controller_options.begin(), o.controller_options.end());
  plant_args.insert(plant_args.end(), o.plant_options.begin(), o.plant_options.end());
  if (lockstep) {
    ctl_args = with(ctl_args, {"--lockstep-timeout", timeout});
    plant_args = with(plant_args, {"--lockstep-timeout", timeout, "--expected-run-s", std::to_string(sc.duration_s)});
  }
  fj::sim::hil::install_stop_handlers();

  std::string error;
  Child plant, ctl;
  const std::int64_t t0 = monotonic_ns();
  // fj-hil watches the bus itself (a third socket; receivers change nothing for the senders):
  // for the plant's first frame (real time) and the controller's REPORTs (--interrupt-after-ticks).
  fj::hal::SocketCanBus watch;
  fj::hal::SocketCanOptions watch_options;
  watch_options.fd_frames = sc.hardware.link_encoder_frames == "can_fd";  // sees them too
  if (const auto st = watch.open(watch_iface.c_str(), watch_options); !st.ok()) throw std::runtime_error(st.what());
  fj::hal::CanFrame f;
  if (lockstep) {
    ctl = spawn((bin / "fj-controller").string(), ctl_args, out + "/controller.log");
    plant = spawn((bin / "fj-plant").string(), plant_args, out + "/plant.log");
  } else {
    // Real time: the plant must be publishing before the controller boots against it.
    plant = spawn((bin / "fj-plant").string(), plant_args, out + "/plant.log");
    const std::int64_t give_up = monotonic_ns() + static_cast<std::int64_t>(o.startup_timeout_s * 1e9);
    bool seen = false;
    while (!seen && !reap(plant) && monotonic_ns() < give_up && !fj::sim::hil::stop_requested()) {
      seen = watch.receive(f) == fj::hal::IoResult::kOk;
      if (!seen) ::usleep(10'000);
    }
    if (!seen) {
      wait_or_stop(plant, monotonic_ns());
      throw std::runtime_error("fj-plant sent nothing within --startup-timeout (" + out + "/plant.log)");
    }
    ctl = spawn((bin / "fj-controller").string(), ctl_args, out + "/controller.log");
  }
  bool interrupted = false;
  const std::int64_t interrupt_at = t0 + static_cast<std::int64_t>(o.interrupt_after_s * 1e9);
  std::int64_t first_run_tick = -1;  // from the controller's REPORTs on the bus
  // Both tools bound their own waits (lockstep: --lockstep-timeout); fj-hil waits for the
  // controller, forwarding SIGINT/SIGTERM and --interrupt-after.
  while (!reap(ctl)) {
    bool ticks_reached = false;
    while (watch.receive(f) == fj::hal::IoResult::kOk) {
      const auto rep = fj::sim::hil::decode_report(f);
      if (!rep || rep->kind != fj::sim::hil::ReportKind::kTickDone || rep->state != fj::LoopState::kRun) continue;
      if (first_run_tick < 0) first_run_tick = rep->tick;
      ticks_reached = ticks_reached ||
                      (o.interrupt_after_ticks > 0 && rep->tick - first_run_tick >= o.interrupt_after_ticks);
    }
    if (!interrupted && ((o.interrupt_after_s > 0 && monotonic_ns() >= interrupt_at) || ticks_reached ||
                         fj::sim::hil::stop_requested())) {
      ::kill(ctl.pid, SIGINT);
      interrupted = true;
    }
    if (lockstep && reap(plant) && plant.exit_code() != 0) {
      // The plant failed: the controller times out by itself within --lockstep-timeout.
      wait_or_stop(ctl, monotonic_ns() + static_cast<std::int64_t>((o.lockstep_timeout_s + 3) * 1e9));
      break;
    }
    ::usleep(10'000);
  }
  if (lockstep) {
    wait_or_stop(plant, monotonic_ns() + static_cast<std::int64_t>((o.lockstep_timeout_s + 3) * 1e9));
  } else {
    // fj-plant drains its socket and lets its drives act on the parting frames when stopped.
    ::kill(plant.pid, SIGTERM);
    wait_or_stop(plant, monotonic_ns() + 5'000'000'000);
  }
  const double wall_s = static_cast<double>(monotonic_ns() - t0) * 1e-9;
  if (ctl.exit_code() != 0) error = "fj-controller exited " + std::to_string(ctl.exit_code()) + " (" + out + "/controller.log)";
  if (plant.exit_code() != 0 && error.empty())
    error = "fj-plant exited " + std::to_string(plant.exit_code()) + " (" + out + "/plant.log)";

  nlohmann::json s;
  try {
    const nlohmann::json cs = load_json(out + "/controller/summary.json");
    const nlohmann::json ps = load_json(out + "/plant/plant_summary.json");
    const int n = sc.model.dof();
    s = cs;
    if (lockstep) {
      const MergedTrace tr = merge_lockstep(out + "/controller/trace.csv", out + "/plant/plant_trace.csv",
                                            out + "/trace.csv", n, sc.period_s,
                                            cs["loop"]["run_start_tick"].get<std::uint64_t>());
      s["rms_error_rad"] = tr.metrics.rms_error_rad;
      s["max_abs_error_rad"] = tr.metrics.max_abs_error_rad;
      s["max_abs_torque_Nm"] = tr.metrics.max_abs_torque_Nm;
      s["ticks"] = tr.rows;
      s["simulated_s"] = static_cast<double>(tr.rows) * sc.period_s;
      s["trace"] = "plant truth joined by tick with the controller's values";
    } else {
      (void)fj::sim::read_trace_csv(out + "/controller/trace.csv");  // checked, as before
      fs::copy_file(out + "/controller/trace.csv", out + "/trace.csv", fs::copy_options::overwrite_existing);
      s["trace"] = "measured by the controller";
    }
    const auto& l = cs["loop"];
    s["firmware"] = {{"boot_ticks", l["run_start_tick"]}, {"final_state", l["final_state"]},
                     {"latched_fault", l["latched_fault"]}, {"frames_received", l["frames_received"]},
                     {"frames_accepted", l["frames_accepted"]}, {"frames_rejected", l["frames_rejected"]},
                     {"frames_sent", l["frames_sent"]}, {"send_busy", l["send_busy"]},
                     {"send_error", l["send_error"]}, {"link_frames_lost", l["link_frames_lost"]},
                     {"missed_ticks", l["missed_ticks"]},
                     {"torque_saturated_ticks", l["torque_saturated_ticks"]},
                     {"torque_slew_limited_ticks", l["torque_slew_limited_ticks"]},
                     {"bridged_samples", l["bridged_samples"]},
                     {"max_bridged_age_ticks", l["max_bridged_age_ticks"]},
                     {"bus_frames_dropped", lockstep ? ps["frames_dropped_in_run"] : ps["frames_dropped"]}};
    if (l.contains("cia402_boot")) s["firmware"]["cia402_boot"] = l["cia402_boot"];  // boot by SDO
    s["plant"] = ps;
  } catch (const std::exception& e) {
    if (error.empty()) error = e.what();
  }
  s["path"] = lockstep ? "hil-lockstep" : "hil-realtime";
  s["hil"] = {{"mode", o.mode}, {"iface", iface}, {"controller_exit", ctl.exit_code()},
              {"plant_exit", plant.exit_code()}, {"interrupt_sent", interrupted},
              {"vmrss_kib_after_join", fj::sim::resident_memory_kib()}};
  s["hil_error"] = error;
  s["wall_time_s"] = wall_s;
  std::ofstream js(out + "/summary.json");
  js << s.dump(2) << '\n';
  if (!js) error = out + "/summary.json: write failed";
  if (!error.empty()) {
    std::fprintf(stderr, "fj-hil: %s\n", error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fj-hil: fj-plant and fj-controller on a CAN interface, one scenario end to end"};
  HilCli o;
  app.add_option("--scenario", o.scenario, "scenario name or file")->required();
  app.add_option("--duration", o.duration_s, "seconds of Run (default: the scenario's)")->check(CLI::PositiveNumber);
  app.add_option("--out", o.out_dir, "output directory (created)")->required();
  app.add_option("--mode", o.mode, "lockstep: the plant clocks the controller, deterministic; realtime: both paced by the wall clock")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--interface,--iface", o.iface,
                 "CAN interface (vcan0, can0), or one per bus of hardware.bus_of_joint, comma-separated "
                 "(default: vcan0, or vcan0,vcan1,... for a scenario on several buses)");
  app.add_option("--interrupt-after", o.interrupt_after_s, "SIGINT to fj-controller after this many seconds (wall)")
      ->check(CLI::PositiveNumber);
  app.add_option("--interrupt-after-ticks", o.interrupt_after_ticks,
                 "lockstep: SIGINT to fj-controller once it reports this many ticks of Run (read off the bus)")
      ->check(CLI::PositiveNumber);
  app.add_option("--startup-timeout", o.startup_timeout_s,
                 "real time: longest wait for fj-plant's first frame before starting fj-controller [s]")
      ->check(CLI::PositiveNumber);
  app.add_option("--lockstep-timeout", o.lockstep_timeout_s, "lockstep: each side's longest wait for the other [s]")
      ->check(CLI::PositiveNumber);
  app.add_flag("--no-rt", o.no_rt, "do not ask for SCHED_FIFO and mlockall");
  app.add_option("--controller-option", o.controller_options, "pass this argument on to fj-controller (repeatable)")
      ->allow_extra_args(false);
  app.add_option("--plant-option", o.plant_options, "pass this argument on to fj-plant (repeatable)")
      ->allow_extra_args(false);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "fj-hil: %s\n", e.what());
    return 2;
  }
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fj-hil: %s\n", e.what());
    return 2;
  }
}
