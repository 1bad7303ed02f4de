// fj-sim: runs one scenario in closed loop and writes DIR/trace.csv and DIR/summary.json.
//   fj-sim --scenario NAME|FILE [--duration S] [--out DIR] [--path direct|firmware]
//          [--controller nonadaptive|adaptive|rigid_ct|motor_pd|singular_perturbation|
//                        feedback_linearization|passivity_based|torque_feedback|
//                        adaptive_passivity]
//          [--robot FILE.urdf] [--scalar double|float] [--trace-every K] [--window-s S]
//          [--delay-compensation none|predict]
// Writes DIR/windows.csv too: rms and max |e_l| per joint over each consecutive S seconds
// (default 5), every tick.
// A progress bar goes to stderr when it is a terminal; otherwise the tool is quiet. Bad options
// or files give one line on stderr and exit status 2; a diverged run still writes its files
// and exits 0 (divergence is a result, recorded in summary.json).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/serial_chains.hpp"

namespace {

void draw_progress(double f) {
  const int width = 40;
  const int filled = static_cast<int>(f * width);
  std::fprintf(stderr, "\r[%.*s%*s] %3d%%", filled, "########################################",
               width - filled, "", static_cast<int>(f * 100));
  if (f >= 1.0) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fj-sim: closed-loop simulation of a flexible-joint arm"};
  std::string scenario_arg;
  std::string out_dir = ".";
  double duration_s = 0;
  app.add_option("--scenario", scenario_arg, "scenario name (host_sim/scenarios/NAME.yaml) or file")
      ->required();
  app.add_option("--duration", duration_s, "simulated duration [s], overrides the scenario")
      ->check(CLI::PositiveNumber);
  app.add_option("--out", out_dir, "output directory (created)");
  std::string path;
  app.add_option("--path", path,
                 "direct: the controller reads the plant state; firmware: the firmware loop over "
                 "the simulated CAN bus (overrides the scenario's `path`)")
      ->check(CLI::IsMember({"direct", "firmware"}));
  std::string controller;
  app.add_option("--controller", controller,
                 "controller law, overrides the scenario's controller.type (its gains come from "
                 "the scenario's controller section; a baseline's missing gains default)")
      ->check(CLI::IsMember(fj::sim::controller_types()));
  fj::sim::enable_serial_chains();
  std::string robot;
  app.add_option("--robot", robot,
                 "URDF of a serial arm (docs/robots.md): replaces the scenario's robot; the "
                 "scenario's per-joint values must name as many joints");
  std::string scalar = "double";
  app.add_option("--scalar", scalar,
                 "the controller's and the firmware loop's scalar: float runs them as on the "
                 "Cortex-M4F (the plant stays double; the two-link arm, every law but the paper's)")
      ->check(CLI::IsMember({"double", "float"}));
  std::size_t trace_every = 1;
  app.add_option("--trace-every", trace_every,
                 "keep every K-th tick in trace.csv (long runs); windows.csv counts every tick")
      ->check(CLI::PositiveNumber);
  double window_s = 0;
  app.add_option("--window-s", window_s, "the windows of windows.csv [s] (default 5)")
      ->check(CLI::PositiveNumber);
  std::string delay;
  app.add_option("--delay-compensation", delay,
                 "the firmware loop's transport-delay compensation, overrides the scenario's "
                 "hardware.delay_compensation (docs/delay.md)")
      ->check(CLI::IsMember({"none", "predict"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "fj-sim: %s\n", e.what());
    return 2;
  }

  try {
    const std::string scenario_path = fj::sim::resolve_scenario_path(scenario_arg);
    fj::sim::Scenario sc = fj::sim::load_scenario(scenario_path, controller, robot);
    // A summary.json keeps the run's scalar beside `params`: a rerun from it without --scalar
    // runs in that scalar again.
    if (app.count("--scalar") == 0) {
      std::ifstream in(scenario_path);
      const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
      if (j.is_object() && j.contains("summary_version") && j.contains("scalar") && j["scalar"].is_string()) {
        scalar = j["scalar"].get<std::string>();
        if (scalar != "double" && scalar != "float")
          throw fj::sim::ScenarioError(scenario_path + ": scalar: must be 'double' or 'float'");
      }
    }
    if (duration_s > 0) sc.duration_s = duration_s;
    if (!path.empty()) sc.path = path;
    if (!delay.empty()) sc.hardware.delay_compensation = delay;
    sc.scalar = scalar;
    sc.trace_every = trace_every;
    sc.window_s = window_s;
    std::filesystem::create_directories(out_dir);
    // Rows go to trace.csv as they are made (bounded memory at any run length; the same bytes
    // and the same summary as a trace kept in memory).
    sc.trace_stream_path = out_dir + "/trace.csv";

    const bool tty = isatty(STDERR_FILENO) != 0;
    const auto t0 = std::chrono::steady_clock::now();
    fj::sim::RunResult r = fj::sim::simulate(sc, tty ? fj::sim::ProgressFn(draw_progress) : nullptr);
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    fj::sim::write_trace_csv(r.windows, out_dir + "/windows.csv");
    nlohmann::json summary = r.summary;
    summary["summary_version"] = 1;
    summary["wall_time_s"] = wall_s;
    summary["real_time_factor"] = wall_s > 0 ? summary["simulated_s"].get<double>() / wall_s : 0.0;
    summary["params"] = fj::sim::to_json(sc);
    std::ofstream js(out_dir + "/summary.json");
    js << summary.dump(2) << '\n';
    if (!js) throw std::runtime_error(out_dir + "/summary.json: write failed");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fj-sim: %s\n", e.what());
    return 2;
  }
  return 0;
}
