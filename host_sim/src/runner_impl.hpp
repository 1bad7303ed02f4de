#pragma once
// The closed-loop run behind fj::sim::simulate, templated on the model: the trace's probes per
// law, the streamed-waypoint sender, the direct path and the run loop. Private to
// host_sim/src/runner*.cpp; each model is instantiated in its own translation unit
// (runner_two_link.cpp, runner_one_link.cpp; runner_chain_N.cpp: the serial chains of N joints).
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

#include "fj/control/feedback_linearization_controller.hpp"
#include "fj/control/rigid_computed_torque_controller.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/firmware_path.hpp"
#include "fj/sim/joint_impedance_spec.hpp"
#include "fj/sim/law_from_spec.hpp"
#include "fj/sim/lyapunov.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/trace_stream.hpp"
#include "fj/sim/waypoint_sender.hpp"

namespace fj::sim::detail {

inline std::vector<std::string> indexed(const std::string& base, int n) {
  std::vector<std::string> v;
  for (int i = 1; i <= n; ++i) v.push_back(base + "_" + std::to_string(i));
  return v;
}

inline void append(std::vector<std::string>& a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
}

template <class V>
void push(std::vector<double>& row, const V& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) row.push_back(static_cast<double>(v(i)));
}

// Per-controller details of the trace: the motor reference, s_m, the Lyapunov function.
template <class Model>
struct Probe;

template <class Model>
struct Probe<NonadaptiveController<Model>> {
  static std::vector<std::string> extra_columns() { return {}; }
  static void extra_values(std::vector<double>&, const NonadaptiveController<Model>&) {}
  static const auto& q_md(const NonadaptiveController<Model>& c) { return c.last().q_md; }
  static const auto& s_m(const NonadaptiveController<Model>& c) { return c.last().s_m; }
  static double v(const Model& truth, const Vec<double, Model::kDof>& ql,
                  const NonadaptiveController<Model>& c, double k) {
    return lyapunov_v1(truth, ql, c.last().s_l, c.last().s_m, k);
  }
};

template <class Model>
struct Probe<AdaptiveController<Model>> {
  static std::vector<std::string> extra_columns() {
    std::vector<std::string> v = indexed("theta_hat", Model::kParams);
    append(v, indexed("J_hat", Model::kDof));
    append(v, indexed("K_hat", Model::kDof));
    return v;
  }
  // Estimates at the tick's time (before this tick's update), like k.
  static void extra_values(std::vector<double>& row, const AdaptiveController<Model>& c,
                           const InitialEstimates<double, Model::kDof, Model::kParams>& before) {
    (void)c;
    push(row, before.theta_hat);
    push(row, before.J_hat);
    push(row, before.K_hat);
  }
  static const auto& q_md(const AdaptiveController<Model>& c) { return c.last().q_md_hat; }
  static const auto& s_m(const AdaptiveController<Model>& c) { return c.last().s_m_hat; }
};

// The other laws have no k or tau_l, and only passivity_based has an s_l, s_m, V and
// Vdot_claimed: the columns a law lacks are written as NaN (never 0, so that nothing mistakes
// them for a measured zero), and summary.json's min_abs_k, k_final, k_zero_events and
// k_energy_deficit are null. qmd is motor_pd's q_m* (the motor set point holding gravity), the
// motor reference of passivity_based and torque_feedback, and NaN for the other three.
template <class Controller>
inline constexpr bool kPaperLaw = false;
template <class Model>
inline constexpr bool kPaperLaw<NonadaptiveController<Model>> = true;
template <class Model>
inline constexpr bool kPaperLaw<AdaptiveController<Model>> = true;
constexpr double kNoMeaning = std::numeric_limits<double>::quiet_NaN();

template <class Controller>
struct BaselineProbe {
  static constexpr int N = Controller::N;
  static std::vector<std::string> extra_columns() { return {}; }
  static Vec<double, N> q_md(const Controller&) { return Vec<double, N>::Constant(kNoMeaning); }
  // The laws with an s_l, s_m and a Lyapunov function of their own override these.
  static Vec<double, N> s_l(const Controller&) { return Vec<double, N>::Constant(kNoMeaning); }
  static Vec<double, N> s_m(const Controller&) { return Vec<double, N>::Constant(kNoMeaning); }
  static double V(const Controller&) { return kNoMeaning; }
  static double Vdot_claimed(const Controller&) { return kNoMeaning; }
};
template <class Model>
struct Probe<RigidComputedTorqueController<Model>> : BaselineProbe<RigidComputedTorqueController<Model>> {};
template <class Model>
struct Probe<SingularPerturbationController<Model>> : BaselineProbe<SingularPerturbationController<Model>> {};
template <class Model>
struct Probe<FeedbackLinearizationController<Model>>
    : BaselineProbe<FeedbackLinearizationController<Model>> {};
// Passivity-based: its own s_l, s_m and V (on the controller's model; the truth's when exact).
template <class Model>
struct Probe<PassivityBasedController<Model>> : BaselineProbe<PassivityBasedController<Model>> {
  using C = PassivityBasedController<Model>;
  static const auto& q_md(const C& c) { return c.last().q_md; }
  static const auto& s_l(const C& c) { return c.last().s_l; }
  static const auto& s_m(const C& c) { return c.last().s_m; }
  static double V(const C& c) { return c.last().V; }
  static double Vdot_claimed(const C& c) { return c.last().Vdot_claimed; }
};
// Torque feedback: qmd is its inverse-dynamics motor reference; its V is a Lyapunov function
// only for a reference at rest, so the trace's V stays NaN.
template <class Model>
struct Probe<TorqueFeedbackController<Model>> : BaselineProbe<TorqueFeedbackController<Model>> {
  static const auto& q_md(const TorqueFeedbackController<Model>& c) { return c.last().q_md; }
};
// Adaptive passivity: qmd is its motor reference; its V needs the true model, so the trace's
// V stays NaN (tests/baselines/adaptive_passivity_test.cpp evaluates it).
template <class Model>
struct Probe<AdaptivePassivityController<Model>> : BaselineProbe<AdaptivePassivityController<Model>> {
  static const auto& q_md(const AdaptivePassivityController<Model>& c) { return c.last().q_md; }
};
// Joint impedance: qmd is theta_d, the motor angles that hold the reference at rest.
template <class Model>
struct Probe<JointImpedanceController<Model>> : BaselineProbe<JointImpedanceController<Model>> {
  static const auto& q_md(const JointImpedanceController<Model>& c) { return c.last().theta_d_rad; }
};
template <class Model>
struct Probe<MotorPdGravityController<Model>> : BaselineProbe<MotorPdGravityController<Model>> {
  static const auto& q_md(const MotorPdGravityController<Model>& c) { return c.last().qm_star_rad; }
};

constexpr double kErrorWindow_s = kTrackingWindow_s;

// rms and max |e_l| per joint over consecutive windows of window_s (rounded to whole ticks),
// every tick.
template <int N>
class WindowMetrics {
 public:
  WindowMetrics(double period_s, double window_s)
      : per_window_(std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(window_s / period_s)))),
        period_s_(period_s),
        last_(static_cast<std::size_t>(std::floor((kTrackingWindow_s - 0.5 * period_s) / period_s)) + 1) {}
  // Tick `tick`'s link error and torque.
  void add(std::size_t tick, const Vec<double, N>& e, const Vec<double, N>& tau_Nm) {
    last_[ticks_ % last_.size()] = e;
    ++ticks_;
    max_tau_ = max_tau_.cwiseMax(tau_Nm.cwiseAbs());
    if (n_ == per_window_) flush();
    if (n_ == 0) start_ = tick;
    sum_sq_ += e.cwiseAbs2();
    max_ = max_.cwiseMax(e.cwiseAbs());
    ++n_;
  }
  // summary.json's metrics over every tick: rms and max |e_l| over the last kTrackingWindow_s
  // (the ticks tracking_metrics takes: t >= t_end - window + T / 2), max |tau| over the run.
  TrackingMetrics trailing() const {
    TrackingMetrics m;
    const std::size_t n = std::min(ticks_, last_.size());
    Vec<double, N> sum_sq = Vec<double, N>::Zero(), mx = Vec<double, N>::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      sum_sq += last_[i].cwiseAbs2();
      mx = mx.cwiseMax(last_[i].cwiseAbs());
    }
    for (int j = 0; j < N; ++j) {
      m.rms_error_rad.push_back(n ? std::sqrt(sum_sq(j) / static_cast<double>(n)) : 0.0);
      m.max_abs_error_rad.push_back(mx(j));
      m.max_abs_torque_Nm.push_back(max_tau_(j));
    }
    return m;
  }
  TraceTable table() {
    flush();
    TraceTable t = std::move(t_);
    t.columns = {"t_start"};
    append(t.columns, indexed("rms_el", N));
    append(t.columns, indexed("max_abs_el", N));
    return t;
  }

 private:
  void flush() {
    if (n_ == 0) return;
    t_.data.push_back(static_cast<double>(start_) * period_s_);
    for (int j = 0; j < N; ++j) t_.data.push_back(std::sqrt(sum_sq_(j) / static_cast<double>(n_)));
    for (int j = 0; j < N; ++j) t_.data.push_back(max_(j));
    sum_sq_.setZero();
    max_.setZero();
    n_ = 0;
  }
  std::size_t per_window_;
  double period_s_;
  std::size_t n_ = 0;
  std::size_t start_ = 0;
  Vec<double, N> sum_sq_ = Vec<double, N>::Zero();
  Vec<double, N> max_ = Vec<double, N>::Zero();
  TraceTable t_;
  std::vector<Vec<double, N>> last_;  // ring of the last ticks' errors
  std::size_t ticks_ = 0;
  Vec<double, N> max_tau_ = Vec<double, N>::Zero();
};

// The direct path: the controller reads the plant state exactly, the plant holds its torque.
template <class Model, class Controller>
class DirectPath {
 public:
  static constexpr int N = Model::kDof;
  bool stepped_before_first_row() const { return false; }
  using Monitor = InteractionMonitor<typename InScalar<typename Controller::T, Model>::type>;
  DirectPath(const Scenario& sc, const Model& truth)
      : plant_(truth, build_plant_options<N>(sc.plant)), x_(build_initial_state<N>(sc.initial)),
        h_(sc.period_s / sc.plant_substeps), substeps_(sc.plant_substeps),
        period_ns_(whole_period_ns(sc.period_s)), external_torques_(sc.external_torques),
        walls_(sc.joint_walls) {
    if (sc.interaction.enabled) {
      using CS = typename Controller::T;
      const auto model = InScalar<CS, Model>::of(build_controller_model(truth, sc.controller));
      monitor_.emplace(model, build_interaction_options<CS, N>(sc.interaction, sc.period_s, model));
      if (!monitor_->valid()) throw ScenarioError(sc.name + ": interaction: invalid options");
    }
  }
  // The collision monitor of scenario `interaction`, or null; its ticks count from the run's tick 0.
  const Monitor* interaction() const { return monitor_ ? &*monitor_ : nullptr; }
  Tick run_tick0() const { return 0; }
  // The walls' torque at the current state; the largest |wall torque| per joint at any plant step.
  Vec<double, N> wall_torque_Nm() const { return fj::sim::wall_torque_Nm<N>(walls_, x_.ql_rad, x_.dql_rad_s); }
  const Vec<double, N>& peak_wall_torque_Nm() const { return peak_wall_Nm_; }

  const PlantState<double, N>& state() const { return x_; }
  const Plant<Model>& plant() const { return plant_; }

  // Tick i's control at time t. Returns an empty string, or why the run must stop.
  // The controller's time is exact (tick i), as the firmware loop's; seconds where the period
  // is not a whole number of nanoseconds.
  std::string control(Controller& ctrl, std::size_t i, double t, Vec<double, N>& tau_Nm) {
    using S = typename Controller::T;
    const JointMeasurement<S, N> y{x_.ql_rad.template cast<S>(), x_.dql_rad_s.template cast<S>(),
                                   x_.qm_rad.template cast<S>(), x_.dqm_rad_s.template cast<S>()};
    const RunTime<S> at = period_ns_ != 0 ? RunTime<S>::of_ticks(i, period_ns_) : RunTime<S>(static_cast<S>(t));
    const auto cmd = ctrl.step(y, at);
    if (cmd.fault != StepFault::kNone)
      return std::string("controller fault at t=") + std::to_string(t) + ": " + describe(cmd.fault);
    tau_Nm = monitor_ ? monitor_->react(y, cmd.tau_Nm, i).template cast<double>() : cmd.tau_Nm.template cast<double>();
    external_Nm_ = external_torque_at<N>(external_torques_, t);
    return {};
  }

  // The walls' torque is held over each plant step (at its value at the step's start).
  void advance(const Vec<double, N>& tau_Nm) {
    for (int j = 0; j < substeps_; ++j) {
      if (walls_.empty()) {
        x_ = plant_.step(x_, tau_Nm, h_, external_Nm_);
        continue;
      }
      const Vec<double, N> wall = wall_torque_Nm();
      peak_wall_Nm_ = peak_wall_Nm_.cwiseMax(wall.cwiseAbs());
      x_ = plant_.step(x_, tau_Nm, h_, external_Nm_ + wall);
    }
  }

  void summarize(nlohmann::json& s) const { s["path"] = "direct"; }

 private:
  Plant<Model> plant_;
  PlantState<double, N> x_;
  double h_;
  int substeps_;
  std::uint32_t period_ns_;
  std::vector<ExternalTorqueSpec> external_torques_;
  Vec<double, N> external_Nm_ = Vec<double, N>::Zero();  // held over the coming period
  std::vector<JointWallSpec> walls_;
  Vec<double, N> peak_wall_Nm_ = Vec<double, N>::Zero();
  std::optional<Monitor> monitor_;
};

// Row i's reference: `law_q` (what the law sampled), or, where the path's law runs off the
// tick (FirmwarePath::law_time_shifted), the trajectory sampled at tick i.
template <class Path, class Controller, class V>
Vec<double, Controller::N> reference_at_row(const Path& path, const Controller& ctrl, std::size_t i,
                                            const V& law_q) {
  if constexpr (requires { path.law_time_shifted(); }) {
    if (path.law_time_shifted()) {
      using S = typename Controller::T;
      return ctrl.trajectory().sample(RunTime<S>::of_ticks(i, path.period_ns())).q_rad.template cast<double>();
    }
  }
  return law_q.template cast<double>();
}

template <class Model, class Controller, class Path>
RunResult run(const Scenario& sc, const Model& truth, Controller& ctrl, Path& path,
              const ProgressFn& progress, WaypointSender<Model::kDof>* sender) {
  constexpr int N = Model::kDof;
  constexpr bool kAdaptive = std::is_same_v<Controller, AdaptiveController<Model>>;
  constexpr bool kPaper = kPaperLaw<Controller>;
  const Plant<Model>& plant = path.plant();

  RunResult out;
  auto& cols = out.trace.columns;
  cols = {"t"};
  for (const char* base : {"qld", "ql", "dql", "qm", "dqm", "qmd", "tau", "sl", "sm"})
    append(cols, indexed(base, N));
  cols.push_back("k");
  append(cols, Probe<Controller>::extra_columns());
  append(cols, indexed("el", N));
  for (const char* c : {"tau_l", "V", "Vdot_claimed", "energy_J"}) cols.push_back(c);
  // The true external torque the plant holds over the row's period (scenario external_torques).
  const bool walls = !sc.joint_walls.empty();
  if (!sc.external_torques.empty() || walls) append(cols, indexed("tau_ext", N));
  // The collision monitor's residual r, its highest level (0 none, 1 contact, 2 collision) and
  // whether a reaction replaces the law's torque, after this tick's sample.
  const auto* monitor = path.interaction();
  if (monitor) {
    append(cols, indexed("r", N));
    cols.push_back("contact_level");
    cols.push_back("reacting");
  }

  const double T = sc.period_s;
  const auto ticks = static_cast<std::size_t>(std::llround(sc.duration_s / T));
  const std::size_t keep_every = std::max<std::size_t>(1, sc.trace_every);
  // Streamed (Scenario::trace_stream_path): rows to the file as they are made, the metrics
  // from every row as tracking_metrics would compute them over the whole trace.
  const bool streamed = !sc.trace_stream_path.empty();
  TraceWriter writer;
  std::optional<StreamingTrackingMetrics> streamed_metrics;
  if (streamed) {
    writer.open(sc.trace_stream_path, cols);
    const auto at = [&](const std::string& c) {
      return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), c) - cols.begin());
    };
    streamed_metrics.emplace(N, T, kErrorWindow_s, 0, at("el_1"), at("tau_1"));
  } else {
    out.trace.data.reserve((ticks / keep_every + 1) * cols.size());
  }
  ResidentMemorySamples rss(ticks);
  std::size_t ticks_run = 0;
  WindowMetrics<N> windows(T, sc.window_s > 0 ? sc.window_s : kTrackingWindow_s);

  bool diverged = false;
  std::string reason;
  std::vector<double> row;
  Vec<double, N> tau = Vec<double, N>::Zero();
  const std::size_t progress_every = std::max<std::size_t>(1, ticks / 100);
  for (std::size_t i = 0; i < ticks; ++i) {
    const double t = static_cast<double>(i) * T;
    const PlantState<double, N> x = path.state();
    double k_before = ctrl.k_status().k;
    InitialEstimates<double, N, Model::kParams> est_before{};
    if constexpr (kAdaptive) est_before = ctrl.estimates();
    if (i == 0 && path.stepped_before_first_row()) {
      // The firmware path's tick 0 ran during boot (the tick that entered Run restarted the
      // controller and stepped it): the state before it is the restarted controller's.
      Controller fresh = ctrl;
      fresh.restart();
      k_before = fresh.k_status().k;
      if constexpr (kAdaptive) est_before = fresh.estimates();
    }
    if (sender) sender->send_until(t);
    reason = path.control(ctrl, i, t, tau);
    if (!reason.empty()) {
      diverged = true;
      break;
    }
    const auto& ev = ctrl.last();
    // The reference at the row's time t: the law's own sample, unless the law ran at another
    // instant (delay compensation steps it at the instant its command acts).
    const Vec<double, N> q_ld = reference_at_row(path, ctrl, i, ev.desired.q_rad);
    row.clear();
    row.push_back(t);
    push(row, q_ld);
    push(row, x.ql_rad);
    push(row, x.dql_rad_s);
    push(row, x.qm_rad);
    push(row, x.dqm_rad_s);
    push(row, Probe<Controller>::q_md(ctrl));
    push(row, tau);
    if constexpr (kPaper) {
      push(row, ev.s_l);
      push(row, Probe<Controller>::s_m(ctrl));
      row.push_back(k_before);
      double v = 0;
      if constexpr (kAdaptive) {
        Probe<Controller>::extra_values(row, ctrl, est_before);
        v = lyapunov_v2(truth, x.ql_rad, ev.s_l, ev.s_m_hat, k_before, est_before, ctrl.adaptation());
      } else {
        v = lyapunov_v1(truth, x.ql_rad, ev.s_l, ev.s_m, k_before);
      }
      push(row, x.ql_rad - q_ld);
      row.push_back(ev.tau_l);
      row.push_back(v);
      row.push_back(claimed_rate(ctrl.gains().K_l, ctrl.gains().K_m, ev.s_l,
                                 Probe<Controller>::s_m(ctrl)));
    } else {
      push(row, Probe<Controller>::s_l(ctrl));
      push(row, Probe<Controller>::s_m(ctrl));
      row.push_back(kNoMeaning);  // k
      push(row, x.ql_rad - q_ld);
      row.push_back(kNoMeaning);  // tau_l
      row.push_back(Probe<Controller>::V(ctrl));
      row.push_back(Probe<Controller>::Vdot_claimed(ctrl));
    }
    row.push_back(plant.energy_J(x));
    if (!sc.external_torques.empty() || walls) {
      Vec<double, N> ext = external_torque_at<N>(sc.external_torques, t);
      if constexpr (requires { path.wall_torque_Nm(); }) ext += path.wall_torque_Nm();
      push(row, ext);
    }
    if (monitor) {
      push(row, monitor->residual());
      row.push_back(static_cast<double>(monitor->level()));
      row.push_back(monitor->reacting() ? 1.0 : 0.0);
    }
    if (streamed) {
      if (i % keep_every == 0) writer.row(row.data());
      streamed_metrics->add(row.data());
    } else if (i % keep_every == 0) {
      out.trace.data.insert(out.trace.data.end(), row.begin(), row.end());
    }
    rss.tick(i);
    ++ticks_run;
    windows.add(i, x.ql_rad - q_ld, tau);

    path.advance(tau);
    if (!path.state().finite()) {
      diverged = true;
      reason = "plant state not finite at t=" + std::to_string(t + T);
      break;
    }
    const double err = (path.state().ql_rad - ctrl.last().desired.q_rad.template cast<double>()).cwiseAbs().maxCoeff();
    if (err > sc.divergence_threshold_rad) {
      diverged = true;
      reason = "link error above divergence_threshold_rad at t=" + std::to_string(t + T);
      break;
    }
    if (progress && i % progress_every == 0) progress(static_cast<double>(i) / static_cast<double>(ticks));
  }
  if (progress) progress(1.0);
  out.windows = windows.table();

  const TraceTable& tr = out.trace;
  // A thinned trace (trace_every > 1) holds too few rows: every tick's metrics instead.
  const TrackingMetrics m = keep_every != 1 ? windows.trailing()
                            : streamed      ? streamed_metrics->result()
                                            : tracking_metrics(tr, N, T, kErrorWindow_s);
  if (streamed) writer.close();
  rss.finish();
  const auto& rms = m.rms_error_rad;
  const auto& maxe = m.max_abs_error_rad;
  const auto& maxtau = m.max_abs_torque_Nm;
  const auto& ks = ctrl.k_status();
  out.summary = {
      {"scenario", sc.name},
      {"controller", sc.controller.type},
      {"duration_s", sc.duration_s},
      {"simulated_s", static_cast<double>(ticks_run) * T},
      {"ticks", ticks_run},
      {"scalar", sc.scalar},
      {"trace_every", keep_every},
      {"error_window_s", kErrorWindow_s},
      {"rms_error_rad", rms},
      {"max_abs_error_rad", maxe},
      {"max_abs_torque_Nm", maxtau},
      {"min_abs_k", static_cast<double>(ks.min_abs_k)},
      {"k_final", static_cast<double>(ks.k)},
      {"k_zero_events", ks.zero_events},
      {"k_energy_deficit", static_cast<double>(ks.energy_deficit)},
      {"diverged", diverged},
      {"diverged_reason", reason},
  };
  if constexpr (!kPaper)
    for (const char* key : {"min_abs_k", "k_final", "k_zero_events", "k_energy_deficit"})
      out.summary[key] = nullptr;
  if (streamed) {
    out.summary["trace_rows"] = writer.rows();
    out.summary["resident_memory"] = rss.json();
  }
  path.summarize(out.summary);
  if (monitor) {
    const auto at_s = [&](Tick k) { return static_cast<double>(k - path.run_tick0()) * T; };
    nlohmann::json events = nlohmann::json::array();
    for (int e = 0; e < monitor->event_count(); ++e) {
      const InteractionEvent& ev = monitor->event(e);
      events.push_back({{"t_s", at_s(ev.tick)}, {"joint", ev.joint}, {"level", describe(ev.level)}});
    }
    nlohmann::json in = {{"reaction", describe(monitor->options().reaction)},
                         {"contact_events", monitor->contact_events()},
                         {"collision_events", monitor->collision_events()},
                         {"reactions", monitor->reactions()},
                         {"reaction_t_s", monitor->reactions() ? nlohmann::json(at_s(monitor->reaction_tick())) : nlohmann::json(nullptr)},
                         {"events", events},
                         {"events_dropped", monitor->events_dropped()}};
    out.summary["interaction"] = in;
  }
  if constexpr (requires { path.peak_wall_torque_Nm(); })
    if (walls) out.summary["peak_wall_torque_Nm"] = std::vector<double>(path.peak_wall_torque_Nm().data(), path.peak_wall_torque_Nm().data() + N);
  if (sender) out.summary["stream"] = sender->summary();
  return out;
}

// Runs the scenario on `truth` (the plant's model), on the direct or the firmware path, with the
// controller (and the loop) in the scalar S.
template <class S, class Model>
RunResult simulate_in(const Scenario& sc, const Model& truth, const ProgressFn& progress) {
  constexpr int N = Model::kDof;
  constexpr bool kDouble = std::is_same_v<S, double>;
  auto traj = build_trajectory<S, N>(sc.trajectory);
  std::unique_ptr<WaypointSender<N>> sender;
  if (sc.trajectory.stream_period_s > 0) {
    if constexpr (kDouble) {
      StreamOptions<double> so;
      so.sample_period_s = sc.trajectory.stream_period_s;
      so.lookahead_samples = sc.trajectory.stream_lookahead_samples;
      sender = std::make_unique<WaypointSender<N>>(traj, so);
      // Waypoints 0 and 1 are there when the first tick runs (also at boot): the sender is one
      // period ahead at the start, so that the reference starts in motion (streamed_reference.hpp).
      // On the firmware path they go out on the bus when the path is built (FirmwarePath).
      if (sc.path != "firmware") sender->send_until(so.sample_period_s);
      traj.kind = TrajectoryKind::kStreamed;
      traj.stream = &sender->ref;
    } else {
      throw ScenarioError(sc.name + ": --scalar float: a streamed trajectory runs in double only");
    }
  }
  // joint_impedance (interaction_law_types): instantiated here only, on the direct path in double
  // and on the arms of two joints or more, to keep its compile out of the other paths and the
  // HIL tools (with_law refuses it by name everywhere else).
  if constexpr (kDouble && N >= 2) {
    if (sc.controller.type == "joint_impedance" && sc.path != "firmware") {
      const Model model = build_controller_model(truth, sc.controller);
      JointImpedanceController<Model> c(model, traj, build_joint_impedance_gains<double, N>(sc.controller), sc.period_s);
      if (sc.controller.friction_compensation.enabled)
        c.set_friction_compensation(build_friction_compensation<double, N>(sc.controller));
      if (!c.config_status().ok())
        throw ScenarioError(sc.name + ": " + c.config_status().field + ": " + describe(c.config_status().error));
      DirectPath<Model, JointImpedanceController<Model>> path(sc, truth);
      return run(sc, truth, c, path, progress, sender.get());
    }
  }
  // The law from sc.controller (law_from_spec.hpp, shared with the HIL tools), its
  // configuration checked there.
  return with_law<S>(sc, truth, traj, [&](auto& c) {
    using C = std::remove_reference_t<decltype(c)>;
    if (sc.path == "firmware") {
      FirmwarePath<Model, C> path(sc, truth, c, sender.get());
      return run(sc, truth, c, path, progress, sender.get());
    }
    DirectPath<Model, C> path(sc, truth);
    return run(sc, truth, c, path, progress, sender.get());
  });
}

// The run in double (every model); --scalar float is refused here (the models whose translation
// unit instantiates simulate_in<float>: runner_two_link_float.cpp).
template <class Model>
RunResult simulate_with(const Scenario& sc, const Model& truth, const ProgressFn& progress) {
  if (sc.scalar != "double")
    throw ScenarioError(sc.name + ": --scalar " + sc.scalar + ": runs on the two-link arm only");
  return simulate_in<double>(sc, truth, progress);
}

}  // namespace fj::sim::detail
