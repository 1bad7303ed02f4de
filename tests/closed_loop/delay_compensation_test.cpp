// Transport-delay compensation in closed loop (fj/loop/delay_predictor.hpp, docs/delay.md): the
// iiwa at iiwa14-move's full gains over four 1 Mbit/s buses, where the feedback is one period
// old and each torque acts 0.3 or 0.5 ms after its tick. 2 s of the move (passivity_based), the
// same run with the prediction off and on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/serial_chains.hpp"

namespace fj::sim {
namespace {

RunResult four_buses(const char* mode) {
  enable_serial_chains();
  Scenario s = load_scenario(resolve_scenario_path("iiwa14-four-buses-predict"));
  s.duration_s = 2.0;
  s.hardware.delay_compensation = mode;
  return simulate(s);
}

double worst(const RunResult& r) {
  const auto v = r.summary["rms_error_rad"].get<std::vector<double>>();
  return *std::max_element(v.begin(), v.end());
}

TEST(DelayCompensation, TheIiwaOverFourBusesTracksAtFullGainsOnlyWithThePrediction) {
  const RunResult off = four_buses("none");
  const RunResult on = four_buses("predict");
  ASSERT_FALSE(on.summary["diverged"].get<bool>()) << on.summary["diverged_reason"];
  EXPECT_EQ(on.summary["firmware"]["latched_fault"].get<int>(), 0);
  EXPECT_EQ(on.summary["firmware"]["torque_saturated_ticks"].get<int>(), 0);
  EXPECT_EQ(on.summary["delay_compensation"]["link_age_ticks"].get<int>(), 1);
  EXPECT_EQ(on.summary["delay_compensation"]["motor_age_ticks"].get<int>(), 1);
  EXPECT_EQ(on.summary["delay_compensation"]["horizon_substeps"].get<int>(), 14);  // 1 ms + 0.4 ms
  std::printf("worst joint's rms over 2 s: prediction off %.3g rad (%d saturated ticks), on %.3g rad\n",
              worst(off), off.summary["firmware"]["torque_saturated_ticks"].get<int>(), worst(on));
  // Measured: off 0.10 rad (676 saturated ticks), on 3.3e-5 rad; the direct path 9.6e-6.
  EXPECT_LT(worst(on), 1e-4);
  EXPECT_GT(worst(off), 100 * worst(on));
}

}  // namespace
}  // namespace fj::sim
