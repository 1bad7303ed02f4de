#pragma once
// The trace of a loop that cannot see the plant (fj-controller, fj-replay): fj-sim's column
// names where the loop has the value, filled from what the firmware loop measured
// (last_measurement(): link and motor angles and velocities as decoded from CAN) and from the
// controller's evaluation of the same tick. Columns: t, qld_*, ql_*, dql_*, qm_*, dqm_*, qmd_*,
// tau_*, sl_*, sm_*, k, el_* (= measured ql - qld). Rows go into a buffer reserved up front:
// record() does not allocate while the capacity lasts (later rows are counted, not stored);
// or, after stream_to(FILE), into FILE as they are made (bounded memory at any run length,
// the same bytes as write_trace_csv of the buffer, the same summary metrics).
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fj/control/adaptive_controller.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/loop/firmware_loop.hpp"
#include "fj/sim/cia402_boot_json.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/trace_stream.hpp"

namespace fj::sim::hil {

// The paper's two laws: the ones with a k state (fj-sim writes k and the k metrics for them only).
template <class Controller>
inline constexpr bool kHasKState = false;
template <class Model>
inline constexpr bool kHasKState<NonadaptiveController<Model>> = true;
template <class Model>
inline constexpr bool kHasKState<AdaptiveController<Model>> = true;

template <class Controller>
class MeasuredTrace {
 public:
  static constexpr int N = Controller::N;
  static constexpr bool kPaperLaw = kHasKState<Controller>;
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  explicit MeasuredTrace(std::size_t max_rows) {
    auto add = [&](const char* base) {
      for (int i = 1; i <= N; ++i) table_.columns.push_back(std::string(base) + "_" + std::to_string(i));
    };
    table_.columns.push_back("t");
    for (const char* base : {"qld", "ql", "dql", "qm", "dqm", "qmd", "tau", "sl", "sm"}) add(base);
    table_.columns.push_back("k");
    add("el");
    width_ = table_.columns.size();
    table_.data.reserve(max_rows * width_);
    row_.reserve(width_);
  }

  // From now on, rows go to `path` (written by close()'s time); the buffer is released.
  void stream_to(const std::string& path, double period_s) {
    writer_.open(path, table_.columns);
    metrics_.emplace(N, period_s, kTrackingWindow_s, 0, 1 + 9 * N + 1, 1 + 6 * N);  // t, el_1, tau_1
    table_.data = {};
    table_.data.shrink_to_fit();
  }
  void close() { writer_.close(); }

  /// Context: loop, after a tick in which the loop ran the controller. `k_before`: the
  /// controller's k before that tick (as fj-sim records it). `q_ld_rad`, when given: the row's
  /// reference (qld, el) instead of the law's own sample (a law stepped off the tick by delay
  /// compensation: the trajectory at the row's tick, as fj-sim's reference_at_row). No
  /// allocation within capacity.
  template <class Loop>
  void record(double t_s, const Loop& loop, const Controller& ctrl, double k_before,
              const Vec<double, N>* q_ld_rad = nullptr) {
    if (!writer_.is_open() && table_.data.size() + width_ > table_.data.capacity()) {
      ++rows_not_stored_;
      return;
    }
    const auto& y = loop.last_measurement();
    const auto& ev = ctrl.last();
    const Vec<double, N> q_ld = q_ld_rad != nullptr ? *q_ld_rad : Vec<double, N>(ev.desired.q_rad.template cast<double>());
    row_.clear();
    auto push = [&](const auto& v) {
      for (Eigen::Index i = 0; i < v.size(); ++i) row_.push_back(static_cast<double>(v(i)));
    };
    auto push_nan = [&] {
      for (int i = 0; i < N; ++i) row_.push_back(kNaN);
    };
    row_.push_back(t_s);
    push(q_ld);
    push(y.ql_rad);
    push(y.dql_rad_s);
    push(y.qm_rad);
    push(y.dqm_rad_s);
    // fj-sim's columns per law (runner_impl.hpp's Probe): qmd is the adaptive law's estimated
    // motor reference, motor_pd's q_m*, the motor reference of the laws that have one, else NaN;
    // sl, sm and k exist for the paper's laws (sm: the adaptive law's estimate) and sl, sm for
    // passivity_based; what a law lacks is NaN.
    if constexpr (requires { ev.q_md_hat; }) push(ev.q_md_hat);
    else if constexpr (requires { ev.qm_star_rad; }) push(ev.qm_star_rad);
    else if constexpr (requires { ev.q_md; }) push(ev.q_md);
    else push_nan();
    push(loop.last_torque_Nm());
    if constexpr (requires { ev.s_l; }) push(ev.s_l);
    else push_nan();
    if constexpr (requires { ev.s_m_hat; }) push(ev.s_m_hat);
    else if constexpr (requires { ev.s_m; }) push(ev.s_m);
    else push_nan();
    row_.push_back(kPaperLaw ? k_before : kNaN);
    push(y.ql_rad - q_ld);
    const double e = (y.ql_rad - q_ld).cwiseAbs().maxCoeff();
    last_abs_error_rad_ = e;
    if (writer_.is_open()) {
      writer_.row(row_.data());
      metrics_->add(row_.data());
    } else {
      table_.data.insert(table_.data.end(), row_.begin(), row_.end());
    }
  }

  double last_abs_error_rad() const { return last_abs_error_rad_; }
  // The rows in memory (none once streamed).
  const TraceTable& table() const { return table_; }
  std::size_t rows() const { return metrics_ ? metrics_->rows() : table_.rows(); }
  std::size_t rows_not_stored() const { return rows_not_stored_; }

  /// fj-sim's summary keys computed from the measured trace (the tracking metrics of
  /// runner.hpp), with `path` ("hil", "replay").
  nlohmann::json summary(const Scenario& sc, const Controller& ctrl, const char* path, bool diverged,
                         const std::string& reason) const {
    const TrackingMetrics m = metrics_ ? metrics_->result() : tracking_metrics(table_, N, sc.period_s);
    const auto& ks = ctrl.k_status();
    nlohmann::json s = {
        {"scenario", sc.name},
        {"controller", sc.controller.type},
        {"path", path},
        {"duration_s", sc.duration_s},
        {"simulated_s", static_cast<double>(rows()) * sc.period_s},
        {"ticks", rows()},
        {"error_window_s", kTrackingWindow_s},
        {"rms_error_rad", m.rms_error_rad},
        {"max_abs_error_rad", m.max_abs_error_rad},
        {"max_abs_torque_Nm", m.max_abs_torque_Nm},
        {"min_abs_k", static_cast<double>(ks.min_abs_k)},
        {"k_final", static_cast<double>(ks.k)},
        {"k_zero_events", ks.zero_events},
        {"k_energy_deficit", static_cast<double>(ks.energy_deficit)},
        {"diverged", diverged},
        {"diverged_reason", reason},
        {"trace_rows_not_stored", rows_not_stored_},
        {"params", to_json(sc)},
    };
    if constexpr (!kPaperLaw)
      for (const char* key : {"min_abs_k", "k_final", "k_zero_events", "k_energy_deficit"}) s[key] = nullptr;
    return s;
  }

 private:
  TraceTable table_;
  TraceWriter writer_;
  std::optional<StreamingTrackingMetrics> metrics_;
  std::vector<double> row_;
  std::size_t width_ = 0;
  std::size_t rows_not_stored_ = 0;
  double last_abs_error_rad_ = 0;
};

/// The loop's counters and state for summary.json's "loop" object.
template <class Loop>
nlohmann::json loop_counters_json(const Loop& loop) {
  const LoopStats& st = loop.stats();
  const auto& rc = loop.reject_counters();
  nlohmann::json reasons = nlohmann::json::array();
  for (const auto n : rc.rejected) reasons.push_back(n);
  nlohmann::json j = {
      {"ticks", st.ticks},
      {"run_ticks", st.run_ticks},
      {"missed_ticks", st.missed_ticks},
      {"frames_received", st.frames_received},
      {"frames_accepted", st.frames_accepted},
      {"frames_rejected", st.frames_rejected},
      {"frames_rejected_by_reason", reasons},
      {"frames_sent", st.frames_sent},
      {"send_busy", st.send_busy},
      {"send_error", st.send_error},
      {"rx_drain_limit_hits", st.rx_drain_limit_hits},
      {"link_frames_lost", st.link_frames_lost},
      {"torque_saturated_ticks", st.torque_saturated_ticks},
      {"torque_slew_limited_ticks", st.torque_slew_limited_ticks},
      {"bridged_samples", st.bridged_samples},
      {"max_bridged_age_ticks", st.max_bridged_age_ticks},
      {"final_state", describe(loop.state())},
      {"latched_fault", static_cast<int>(loop.latched_fault())},
  };
  // Boot by SDO (the drives of fj-controller and fj-replay are an AnyDriveBus): fj-sim's keys.
  if constexpr (requires { cia402_boot_json(loop.drives()); })
    if (nlohmann::json boot = cia402_boot_json(loop.drives()); !boot.is_null()) j["cia402_boot"] = boot;
  return j;
}

}  // namespace fj::sim::hil
