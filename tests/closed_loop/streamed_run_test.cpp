// paper-case1 with its sinusoid streamed at 100 Hz (trajectory.stream) against the compiled-in
// run, 20 s, each law tracking its own reference. The streamed reference is the sinusoid 60 ms
// late (the look-ahead), so the fair compiled-in run is the sinusoid with its phase moved by
// -w * 60 ms; the goal is the same tracking error within 10 %.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"

namespace fj::sim {
namespace {

Scenario case1(const std::string& controller, bool streamed, const std::string& path,
                double phase_rad = 0) {
  Scenario s = load_scenario(resolve_scenario_path("paper-case1-streamed"), controller);
  if (!streamed) s.trajectory.stream_period_s = 0;
  for (double& p : s.trajectory.phase_rad) p = phase_rad;
  s.path = path;
  return s;
}

double worst_rms(const RunResult& r) {
  return std::max(r.summary["rms_error_rad"][0].get<double>(), r.summary["rms_error_rad"][1].get<double>());
}

// Measured (direct path, rms over the last 5 s, worse link; compiled-in delayed / streamed /
// compiled-in undelayed): nonadaptive 0.03303 / 0.03305 / 0.03745 (the paper's law does not
// converge, and its residual oscillation depends on the reference's phase by itself: 12 % for
// 60 ms); passivity_based 2.97e-6 / 2.97e-6 / 2.97e-6; torque_feedback 1.73e-6 / 1.73e-6 /
// 1.85e-6; singular_perturbation 4.07e-3 for all three.
TEST(StreamedRun, EveryLawTracksTheStreamedSinusoidAsWellAsTheCompiledOne) {
  for (const char* c : {"nonadaptive", "passivity_based", "torque_feedback", "singular_perturbation"}) {
    const RunResult delayed = simulate(case1(c, false, "direct", -0.06));  // w = 1 rad/s
    const RunResult undelayed = simulate(case1(c, false, "direct"));
    const RunResult streamed = simulate(case1(c, true, "direct"));
    ASSERT_FALSE(streamed.summary["diverged"].get<bool>()) << c;
    const double a = worst_rms(delayed), b = worst_rms(streamed);
    std::printf("%-22s rms over the last 5 s: compiled, 60 ms late %.4g; streamed %.4g (ratio %.4f); "
                "compiled %.4g rad\n", c, a, b, b / a, worst_rms(undelayed));
    EXPECT_LT(std::fabs(b / a - 1.0), 0.10) << c;
    EXPECT_EQ(streamed.summary["stream"]["held"].get<int>(), 0) << c;
    EXPECT_EQ(streamed.summary["stream"]["accepted"].get<int>(), 2000) << c;  // 0 .. 19.99 s
  }
}

// Through the firmware loop and the simulated bus, the waypoints as frames (binary32
// positions, fj/protocol/waypoint_frame.hpp): the streamed run tracks as on the direct path (no
// waypoint held, late, lost or incomplete), and the reference in the trace is the sinusoid
// 60 ms late to the frames' rounding (measured: largest difference 6.8e-8 rad).
TEST(StreamedRun, TheFirmwarePathTracksTheStreamedReferenceToo) {
  const RunResult fw = simulate(case1("nonadaptive", true, "firmware"));
  const RunResult direct = simulate(case1("nonadaptive", true, "direct"));
  ASSERT_FALSE(fw.summary["diverged"].get<bool>());
  EXPECT_NEAR(worst_rms(fw), worst_rms(direct), 1e-4);
  EXPECT_EQ(fw.summary["stream"]["held"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(fw.summary["stream"]["delay_s"].get<double>(), 0.06);
  const auto& st = fw.summary["stream"];
  EXPECT_TRUE(st["over_bus"].get<bool>());
  EXPECT_EQ(st["accepted"].get<int>(), 2000);  // 0 .. 19.99 s
  EXPECT_EQ(st["frames_taken"].get<int>(), 2 * st["accepted"].get<int>());
  EXPECT_EQ(st["incomplete"].get<int>() + st["stale"].get<int>() + st["repeated"].get<int>(), 0);
  EXPECT_EQ(st["frames_not_sent"].get<int>(), 0);
  EXPECT_FALSE(direct.summary["stream"]["over_bus"].get<bool>());
  const auto& tr = fw.trace;
  const std::size_t c_qld = tr.column("qld_1");
  double worst = 0;
  for (std::size_t r = 1000; r < tr.rows(); ++r) {
    const double t = tr.at(r, 0);
    worst = std::max(worst, std::fabs(tr.at(r, c_qld) - (1.0 - 0.5 * std::sin(t - 0.06))));
  }
  std::printf("firmware path, streamed over the bus: largest |qld_1 - q_ld(t - 60 ms)| %.3g rad\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(StreamedRun, BadStreamKeysAreRefusedByName) {
  const auto err = [](const std::string& stream) {
    std::string text;
    {
      std::ifstream in(resolve_scenario_path("paper-case1-streamed"));
      std::stringstream ss;
      ss << in.rdbuf();
      text = ss.str();
    }
    const std::string from = "stream: {period_s: 0.01, lookahead_samples: 6}";
    text.replace(text.find(from), from.size(), stream);
    try {
      parse_scenario(text, "t.yaml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("stream: {period_s: 0}").find("trajectory.stream.period_s"), std::string::npos);
  EXPECT_NE(err("stream: {period_s: 0.01, lookahead_samples: 4}").find("lookahead_samples"), std::string::npos);
  EXPECT_NE(err("stream: {period_s: 0.01, rate: 3}").find("trajectory.stream.rate"), std::string::npos);
  EXPECT_EQ(err("stream: {period_s: 0.02}"), "");
}

}  // namespace
}  // namespace fj::sim
