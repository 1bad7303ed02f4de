#pragma once
// The closed-loop runner: plant (RK4, plant_substeps steps per control period, torque held)
// and a controller stepping once per period on exact measurements. Host-side.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fj/sim/scenario.hpp"

namespace fj::sim {

struct TraceTable {
  std::vector<std::string> columns;
  std::vector<double> data;  // row-major
  std::size_t rows() const { return columns.empty() ? 0 : data.size() / columns.size(); }
  double at(std::size_t row, std::size_t col) const { return data[row * columns.size() + col]; }
  std::size_t column(const std::string& name) const;  // throws std::out_of_range if absent
};

struct RunResult {
  TraceTable trace;
  nlohmann::json summary;  // everything of summary.json except timing
  // Per consecutive window of the run (Scenario::window_s, default kTrackingWindow_s), over
  // every tick (also with trace_every > 1):
  // columns t_start, rms_el_1..N, max_abs_el_1..N [rad] (fj-sim writes windows.csv).
  TraceTable windows;
};

using ProgressFn = std::function<void(double fraction)>;

// Runs the scenario on the direct path (controller sees the plant state exactly).
// Throws ScenarioError if the controller rejects its configuration.
RunResult simulate(const Scenario& scenario, const ProgressFn& progress = {});

// Serial chains (model.type serial_chain) run in the tools that call
// fj::sim::enable_serial_chains() (fj/sim/serial_chains.hpp, library fj_sim_chains) once in main:
// their seven instantiations take minutes to build, and most binaries do not need them.
// Elsewhere simulate() refuses such a scenario with a ScenarioError.
using ModelRunner = RunResult (*)(const Scenario&, const ProgressFn&);
void register_serial_chain_runner(ModelRunner runner);

// The tracking metrics of summary.json: rms and max |el_j| over the rows with
// t >= t_end - window_s (+ half a period), max |tau_j| over all rows. Needs columns t (first),
// el_1..el_N and tau_1..tau_N. Shared by fj-sim and the HIL tools (fj-controller, fj-replay).
inline constexpr double kTrackingWindow_s = 5.0;
struct TrackingMetrics {
  std::vector<double> rms_error_rad;
  std::vector<double> max_abs_error_rad;
  std::vector<double> max_abs_torque_Nm;
};
TrackingMetrics tracking_metrics(const TraceTable& t, int joints, double period_s,
                                 double window_s = kTrackingWindow_s);

void write_trace_csv(const TraceTable& t, const std::string& path);
// Reads a file write_trace_csv wrote (a header of column names, then rows of numbers, every
// row as wide as the header). Throws std::runtime_error naming the file and line otherwise.
TraceTable read_trace_csv(const std::string& path);

}  // namespace fj::sim
