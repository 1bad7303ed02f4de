// fj-sim --scalar float: the firmware loop and the law in float, as on the Cortex-M4F, the plant
// in double. On paper-case1 with passivity_based the float run tracks as the double one does
// (measured over the last 5 of 20 s: 3.00e-6 / 1.21e-6 rad float, 3.07e-6 / 1.18e-6 double),
// and it really is float: its torques differ from double's by far more than double's rounding.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"

namespace fj::sim {
namespace {

Scenario passivity_case1(const char* scalar) {
  Scenario s = load_scenario(resolve_scenario_path("paper-case1"), "passivity_based");
  s.duration_s = 20;
  s.path = "firmware";
  s.scalar = scalar;
  return s;
}

TEST(FloatPath, TracksAsDoubleDoesAndIsFloat) {
  const RunResult f = simulate(passivity_case1("float"));
  const RunResult d = simulate(passivity_case1("double"));
  ASSERT_FALSE(f.summary["diverged"].get<bool>()) << f.summary["diverged_reason"];
  EXPECT_EQ(f.summary["scalar"], "float");
  EXPECT_EQ(f.summary["firmware"]["final_state"], "Run");
  for (int j = 0; j < 2; ++j) {
    const double rf = f.summary["rms_error_rad"][j].get<double>();
    const double rd = d.summary["rms_error_rad"][j].get<double>();
    EXPECT_LT(rf, 1e-5) << j;
    EXPECT_LT(rf, 1.5 * rd) << j;
    EXPECT_GT(rf, rd / 1.5) << j;
  }
  const std::size_t c = f.trace.column("tau_1");
  double worst = 0;
  for (std::size_t r = 0; r < std::min(f.trace.rows(), d.trace.rows()); ++r)
    worst = std::max(worst, std::fabs(f.trace.at(r, c) - d.trace.at(r, c)));
  EXPECT_GT(worst, 1e-4);  // float's rounding reaches the torque
}

TEST(FloatPath, RefusesWhatItCannotRunByName) {
  Scenario s = load_scenario(resolve_scenario_path("paper-case1"));  // the paper's nonadaptive law
  s.scalar = "float";
  s.duration_s = 0.1;
  try {
    (void)simulate(s);
    FAIL() << "ran";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("--scalar float"), std::string::npos) << e.what();
  }
  Scenario chain = load_scenario(resolve_scenario_path("three_joint-move"));
  chain.scalar = "float";
  EXPECT_THROW((void)simulate(chain), ScenarioError);
}

// A thinned trace keeps every K-th tick; the summary's metrics still count every tick.
TEST(FloatPath, ATraceThinnedByTraceEveryKeepsTheSummaryExact) {
  Scenario s = passivity_case1("double");
  const RunResult all = simulate(s);
  s.trace_every = 7;
  const RunResult thin = simulate(s);
  EXPECT_EQ(thin.trace.rows(), (all.trace.rows() + 6) / 7);
  EXPECT_EQ(thin.summary["ticks"], all.summary["ticks"]);
  EXPECT_EQ(thin.summary["rms_error_rad"], all.summary["rms_error_rad"]);
  EXPECT_EQ(thin.summary["max_abs_error_rad"], all.summary["max_abs_error_rad"]);
  EXPECT_EQ(thin.summary["max_abs_torque_Nm"], all.summary["max_abs_torque_Nm"]);
  EXPECT_EQ(thin.windows.data, all.windows.data);
  EXPECT_EQ(all.windows.rows(), 4u);  // 20 s in 5 s windows
}

}  // namespace
}  // namespace fj::sim
