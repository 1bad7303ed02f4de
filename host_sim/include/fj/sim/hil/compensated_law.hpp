#pragma once
// The loop's controller of fj-controller and fj-replay, composed as fj-sim's firmware path
// composes it (firmware_path.hpp's FirmwarePath): the scenario's law behind
// DelayCompensatedController with a DelayPredictor on the law's nominal model
// (build_controller_model) and the firmware path's DelayOptions (FirmwarePathConfig::delay, from
// derive_delay_options). Always wrapped: with hardware.delay_compensation none the wrapper steps
// the law bit for bit, so one loop type serves both modes. The HIL tools' laws are in double
// (with_scenario_controller), where FirmwarePath's cast of the options to the loop's scalar is the
// identity. Host-only (throws ScenarioError); the tick path stays the firmware's.
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "fj/loop/delay_compensated_controller.hpp"
#include "fj/loop/delay_predictor.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/firmware_path_config.hpp"
#include "fj/sim/scenario.hpp"

namespace fj::sim::hil {

template <class Model, class Law>
class CompensatedLaw {
 public:
  static_assert(std::is_same_v<typename Law::T, double>, "the HIL tools' laws run in double");
  static constexpr int N = Model::kDof;
  using Predictor = DelayPredictor<Model>;
  using Controller = DelayCompensatedController<Law, Predictor>;

  CompensatedLaw(const Scenario& sc, const Model& truth, Law& law, const DelayOptions<double, N>& delay)
      : predictor_(build_controller_model(truth, sc.controller), delay, sc.period_s), controller_(law, predictor_) {
    if (const ConfigStatus st = predictor_.check_period_ns(whole_period_ns(sc.period_s)); !st.ok())
      throw ScenarioError(sc.name + ": " + st.field + ": " + describe(st.error));
  }
  CompensatedLaw(const CompensatedLaw&) = delete;
  CompensatedLaw& operator=(const CompensatedLaw&) = delete;

  // The predictor learns the torque in force from the loop (after its limiter), as in fj-sim.
  template <class Loop>
  void attach(const Loop& loop) {
    controller_.take_applied_torque(loop.last_torque_Nm());
  }
  Controller& controller() { return controller_; }
  const Predictor& predictor() const { return predictor_; }
  // Whether the law steps at an instant other than the tick (FirmwarePath::law_time_shifted):
  // then a trace row's reference is the trajectory at the row's tick, not the law's sample.
  bool law_time_shifted() const { return predictor_.active() && predictor_.target_substeps() != 0; }
  // summary.json's "delay_compensation", with fj-sim's firmware path's keys.
  nlohmann::json summary_json() const {
    const auto& d = predictor_.options();
    std::vector<double> command_delay_s;
    for (int j = 0; j < N; ++j) command_delay_s.push_back(d.command_delay_s(j));
    return {{"mode", describe(d.mode)},
            {"link_age_ticks", d.link_age_ticks},
            {"motor_age_ticks", d.motor_age_ticks},
            {"command_delay_s", command_delay_s},
            {"prediction_substeps", d.substeps},
            {"horizon_substeps", predictor_.horizon_substeps()}};
  }

 private:
  Predictor predictor_;
  Controller controller_;
};

}  // namespace fj::sim::hil
