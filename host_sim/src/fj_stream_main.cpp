// fj-stream: a host streaming a reference to the firmware, waypoint frames from a CSV over
// SocketCAN (fj/protocol/waypoint_frame.hpp, docs/can/protocol.md).
//   fj-stream --csv FILE [--interface IF] [--node ID] [--start-index K] [--no-pace]
//   fj-stream --scenario NAME|FILE --write-csv FILE [--duration S]
// The CSV has a header `t,q_1,..,q_N` and one row per waypoint, t uniformly spaced by the
// stream's period h (1e-9 s tolerance). Row i is waypoint K + i, sent as N frames (joint 0
// first) at wall time origin + i h, origin the start (one clock_nanosleep per row; --no-pace
// sends as fast as the socket takes them). The firmware's reference follows the waypoints
// 6 h later (its look-ahead); it enables the drives only once it has one, so start the stream
// with the arm where the first row is. Prints one JSON object: rows, frames sent, frames the
// socket refused, the period, and the largest lateness of a row's send [us] (what this host's
// scheduling did, not a test verdict).
// --write-csv samples a scenario's trajectory at its trajectory.stream period (or 10 ms) for
// its duration: the CSV of paper-case1-streamed's sinusoid, for instance.
// Exit 2 on bad input (the file and line), 3 when the interface cannot be opened.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "fj/hal/socketcan/socket_can_bus.hpp"
#include "fj/protocol/link_encoder_config.hpp"
#include "fj/protocol/waypoint_frame.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/hil/realtime_clock.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"

namespace {

namespace wp = fj::protocol::waypoint;

struct StreamCli {
  std::string csv;
  std::string iface = "vcan0";
  int node = wp::kDefaultNodeId;
  std::uint32_t start_index = 0;
  bool no_pace = false;
  std::string scenario;
  std::string write_csv;
  double duration_s = 0;
};

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The waypoint table: N joint columns and the period, validated.
struct Waypoints {
  fj::sim::TraceTable table;
  int joints = 0;
  double period_s = 0;
};

Waypoints read_waypoints(const std::string& path) {
  Waypoints w;
  try {
    w.table = fj::sim::read_trace_csv(path);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  const auto& cols = w.table.columns;
  if (cols.empty() || cols[0] != "t") throw InputError(path + ": the first column must be t");
  w.joints = static_cast<int>(cols.size()) - 1;
  if (w.joints < 1 || w.joints > wp::kMaxJoints)
    throw InputError(path + ": " + std::to_string(w.joints) + " joint columns (1.." +
                     std::to_string(wp::kMaxJoints) + " per stream node)");
  for (int j = 0; j < w.joints; ++j)
    if (cols[static_cast<std::size_t>(j) + 1] != "q_" + std::to_string(j + 1))
      throw InputError(path + ": column " + std::to_string(j + 2) + " must be q_" + std::to_string(j + 1));
  const std::size_t rows = w.table.rows();
  if (rows < 2) throw InputError(path + ": at least two waypoints are needed (the period is their spacing)");
  w.period_s = w.table.at(1, 0) - w.table.at(0, 0);
  if (!(w.period_s > 0)) throw InputError(path + ":3: t must increase");
  for (std::size_t r = 0; r < rows; ++r) {
    const std::string where = path + ":" + std::to_string(r + 2) + ": ";
    const double t = w.table.at(r, 0);
    if (std::fabs(t - (w.table.at(0, 0) + static_cast<double>(r) * w.period_s)) > 1e-9)
      throw InputError(where + "t is not on the uniform grid of the first two rows (period " +
                       std::to_string(w.period_s) + " s)");
    for (int j = 0; j < w.joints; ++j) {
      const double q = w.table.at(r, static_cast<std::size_t>(j) + 1);
      if (!std::isfinite(q) || std::fabs(q) > static_cast<double>(wp::kMaxAbsPosition))
        throw InputError(where + "q_" + std::to_string(j + 1) + " is not a finite position within 1e4");
    }
  }
  return w;
}

int write_scenario_csv(const StreamCli& o) {
  const fj::sim::Scenario sc = fj::sim::load_scenario(fj::sim::resolve_scenario_path(o.scenario));
  const double h = sc.trajectory.stream_period_s > 0 ? sc.trajectory.stream_period_s : 0.01;
  const double duration = o.duration_s > 0 ? o.duration_s : sc.duration_s;
  const int n = sc.model.dof();
  auto emit = [&](auto traj) {
    std::ofstream out(o.write_csv);
    if (!out) throw InputError(o.write_csv + ": cannot write");
    out << "t";
    for (int j = 1; j <= n; ++j) out << ",q_" << j;
    out << '\n';
    char buf[32];
    const auto rows = static_cast<std::size_t>(std::llround(duration / h));
    for (std::size_t k = 0; k < rows; ++k) {
      const double t = static_cast<double>(k) * h;
      std::snprintf(buf, sizeof buf, "%.9g", t);
      out << buf;
      const auto q = traj.sample(t).q_rad;
      for (int j = 0; j < n; ++j) {
        std::snprintf(buf, sizeof buf, ",%.17g", q(j));
        out << buf;
      }
      out << '\n';
    }
    if (!out) throw InputError(o.write_csv + ": write failed");
    std::printf("{\"rows\": %zu, \"period_s\": %.9g, \"joints\": %d}\n", rows, h, n);
    return 0;
  };
  if (n == 1) return emit(fj::sim::build_trajectory<double, 1>(sc.trajectory));
  if (n == 2) return emit(fj::sim::build_trajectory<double, 2>(sc.trajectory));
  throw InputError(sc.name + ": --write-csv samples one- and two-joint scenarios");
}

int stream(const StreamCli& o) {
  const Waypoints w = read_waypoints(o.csv);
  if (o.node < fj::protocol::link::kFirstNodeId || o.node > fj::protocol::link::kLastNodeId)
    throw InputError("--node: the stream's node must be in the flexjoint range 0x20..0x3E");
  fj::hal::SocketCanBus sock;
  if (const auto st = sock.open(o.iface.c_str(), {}); !st.ok()) {
    std::fprintf(stderr, "fj-stream: %s\n", st.what());
    return 3;
  }
  const auto period_ns = static_cast<std::int64_t>(std::llround(w.period_s * 1e9));
  const std::int64_t origin_ns = fj::sim::hil::monotonic_ns();
  std::uint64_t sent = 0, refused = 0;
  std::int64_t worst_late_ns = 0;
  for (std::size_t r = 0; r < w.table.rows(); ++r) {
    if (!o.no_pace) {
      const std::int64_t due = origin_ns + static_cast<std::int64_t>(r) * period_ns;
      while (!fj::sim::hil::sleep_until_ns(due)) {
      }
      worst_late_ns = std::max(worst_late_ns, fj::sim::hil::monotonic_ns() - due);
    }
    for (int j = 0; j < w.joints; ++j) {
      const wp::Waypoint p{static_cast<std::uint8_t>(j), o.start_index + static_cast<std::uint32_t>(r),
                           static_cast<float>(w.table.at(r, static_cast<std::size_t>(j) + 1))};
      if (sock.send(wp::encode(static_cast<std::uint8_t>(o.node), p)) == fj::hal::IoResult::kOk) ++sent;
      else ++refused;
    }
  }
  nlohmann::json s = {{"csv", o.csv},           {"interface", o.iface},      {"node_id", o.node},
                      {"joints", w.joints},     {"rows", w.table.rows()},    {"period_s", w.period_s},
                      {"first_index", o.start_index}, {"frames_sent", sent}, {"frames_refused", refused},
                      {"paced", !o.no_pace},    {"max_late_us", static_cast<double>(worst_late_ns) * 1e-3}};
  std::printf("%s\n", s.dump().c_str());
  return refused == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fj-stream: stream waypoints from a CSV to the firmware over SocketCAN"};
  StreamCli o;
  app.add_option("--csv", o.csv, "waypoints: header t,q_1,..,q_N; one row per stream period")
      ->check(CLI::ExistingFile);
  app.add_option("--interface", o.iface, "SocketCAN interface (default vcan0)");
  app.add_option("--node", o.node, "the stream's node id (default 0x36)");
  app.add_option("--start-index", o.start_index, "index of the first row's waypoint");
  app.add_flag("--no-pace", o.no_pace, "send every row at once instead of one per period");
  app.add_option("--scenario", o.scenario, "with --write-csv: the scenario whose trajectory to sample");
  app.add_option("--write-csv", o.write_csv, "write the scenario's trajectory as a waypoint CSV and exit");
  app.add_option("--duration", o.duration_s, "with --write-csv: seconds to sample (default: the scenario's)")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    if (!o.write_csv.empty()) {
      if (o.scenario.empty()) throw InputError("--write-csv needs --scenario");
      return write_scenario_csv(o);
    }
    if (o.csv.empty()) throw InputError("--csv FILE (or --scenario NAME --write-csv FILE)");
    return stream(o);
  } catch (const InputError& e) {
    std::fprintf(stderr, "fj-stream: %s\n", e.what());
    return 2;
  } catch (const fj::sim::ScenarioError& e) {
    std::fprintf(stderr, "fj-stream: %s\n", e.what());
    return 2;
  }
}
