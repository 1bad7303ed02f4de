// fj-collision: the offline collision observer (docs/interaction.md). Replays a log with
// fj-identify's columns (t, ql_i, qm_i, tau_i; read by fj-identify's reader,
// fj/sim/identify/log.hpp) through the firmware's InteractionMonitor (the momentum observer the
// loop runs, in double, reaction none), so that thresholds can be tuned on recorded data:
//   fj-collision --robot ARM.urdf --log LOG.csv [--model model.json | --scenario S.yaml |
//                --stiffness-Nm-per-rad K1,..] [--contact-threshold-Nm ..] [--collision-threshold-Nm ..]
//                [--observer-gain-per-s ..] [--velocity estimator|central] [--out r.csv] [--events ev.csv]
// Writes t, r_1..r_N, contact_level per sample (stdout or --out) and the events: t_s, joint
// (0-based, as summary.json's interaction.events), level (contact, collision, none) (--events,
// else at the end of stdout after a blank line). A one-line summary goes to stderr.
// What enters r: the URDF's rigid body (M, C, g), K, the period of the log's t. J and friction
// are motor side and do not enter the link-side observer.
// Bad input (a missing file or column, a non-finite value, t not increasing, the wrong joint
// count, a malformed list): one line on stderr naming the problem, exit status 2.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "fj/interaction/interaction_monitor.hpp"
#include "fj/loop/velocity_estimator.hpp"
#include "fj/sim/hardware_defaults.hpp"
#include "fj/sim/identify/log.hpp"
#include "fj/sim/robots/chain_description.hpp"
#include "fj/sim/scenario.hpp"

namespace {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Settings {
  std::vector<double> stiffness_Nm_per_rad, gain_per_s, contact_Nm, collision_Nm;
  double gravity_m_s2 = 9.81;
  bool central = false;  // velocity by central differences instead of the loop's estimator
  double bandwidth_rad_s = fj::sim::hardware_defaults::kEstimatorBandwidth_rad_s;
  double start_s = -1;   // the observer starts at the first sample at or after it; < 0: row 0
};

// One value per joint: a list of N, or one value for every joint.
std::vector<double> per_joint(const std::vector<double>& v, int n, const std::string& name) {
  if (v.size() == 1) return std::vector<double>(static_cast<std::size_t>(n), v[0]);
  if (static_cast<int>(v.size()) != n)
    throw UsageError(name + ": " + std::to_string(v.size()) + " values for a robot of " + std::to_string(n) +
                     " joints (give " + std::to_string(n) + " or one)");
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) throw UsageError(name + ": value " + std::to_string(i + 1) + " is not finite");
  return v;
}

// model.json as fj-identify writes it (fj/sim/identify/output.hpp): stiffness_Nm_per_rad (a
// list, null where not identified) and gravity_m_s2.
void read_model_json(const std::string& path, int n, Settings& s) {
  std::ifstream in(path);
  if (!in) throw UsageError(path + ": cannot open the model");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(path + ": not JSON (" + e.what() + ")");
  }
  const auto k = j.find("stiffness_Nm_per_rad");
  if (!j.is_object() || k == j.end() || !k->is_array())
    throw UsageError(path + ": no list 'stiffness_Nm_per_rad' (a model.json of fj-identify has one)");
  if (static_cast<int>(k->size()) != n)
    throw UsageError(path + ": stiffness_Nm_per_rad has " + std::to_string(k->size()) + " joints, the robot " +
                     std::to_string(n));
  s.stiffness_Nm_per_rad.clear();
  for (std::size_t i = 0; i < k->size(); ++i) {
    const auto& v = (*k)[i];
    if (!v.is_number())
      throw UsageError(path + ": stiffness_Nm_per_rad of joint " + std::to_string(i + 1) +
                       " is not identified (give --stiffness-Nm-per-rad)");
    s.stiffness_Nm_per_rad.push_back(v.get<double>());
  }
  if (const auto g = j.find("gravity_m_s2"); g != j.end()) {
    if (!g->is_number()) throw UsageError(path + ": gravity_m_s2 is not a number");
    s.gravity_m_s2 = g->get<double>();
  }
}

// K, gravity, the observer's gains and thresholds and the estimator's bandwidth of a scenario
// (or of a summary.json's params).
void read_scenario(const std::string& path, int n, Settings& s) {
  const fj::sim::Scenario sc = fj::sim::load_scenario(path);
  if (sc.model.dof() != n)
    throw UsageError(path + ": the scenario's arm has " + std::to_string(sc.model.dof()) + " joints, the robot " +
                     std::to_string(n));
  s.stiffness_Nm_per_rad = sc.model.stiffness_Nm_per_rad;
  s.gravity_m_s2 = sc.model.gravity_m_s2;
  s.bandwidth_rad_s = sc.hardware.estimator_bandwidth_rad_s;
  if (sc.interaction.enabled) {
    if (!sc.interaction.observer_gain_per_s.empty()) s.gain_per_s = sc.interaction.observer_gain_per_s;
    s.contact_Nm = sc.interaction.contact_threshold_Nm;
    s.collision_Nm = sc.interaction.collision_threshold_Nm;
  }
}

// Velocities of every column: the loop's estimator (fj/loop/velocity_estimator.hpp: predict,
// then correct with the sample, each period; it starts at rest at the first sample) or central
// differences (second-order one-sided at the ends). Central differences look one sample ahead:
// at an impact r then rises one sample early.
Eigen::MatrixXd velocities(const Eigen::MatrixXd& x, double period_s, const Settings& s) {
  Eigen::MatrixXd v(x.rows(), x.cols());
  const Eigen::Index n = x.rows();
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    if (s.central) {
      for (Eigen::Index k = 1; k + 1 < n; ++k) v(k, c) = (x(k + 1, c) - x(k - 1, c)) / (2 * period_s);
      // The ends: second-order one-sided differences (the log has at least 3 rows).
      v(0, c) = (-3 * x(0, c) + 4 * x(1, c) - x(2, c)) / (2 * period_s);
      v(n - 1, c) = (3 * x(n - 1, c) - 4 * x(n - 2, c) + x(n - 3, c)) / (2 * period_s);
      continue;
    }
    fj::VelocityEstimator<double> e;
    e.configure(s.bandwidth_rad_s, period_s);
    for (Eigen::Index k = 0; k < n; ++k) {
      e.predict();
      e.correct(x(k, c));
      v(k, c) = e.velocity();
    }
  }
  return v;
}

struct Replay {
  Eigen::MatrixXd r_Nm;                 // samples x joints (zero before the start)
  std::vector<int> level;               // the highest level per sample
  std::vector<fj::InteractionEvent> events;
  std::uint32_t dropped = 0;
  Eigen::Index start = 0;
};

template <int N>
Replay replay(const fj::SerialChain<double, N>& rigid, const fj::sim::identify::JointLog& log, const Settings& s) {
  using Vector = fj::Vec<double, N>;
  fj::SerialChain<double, N> model = rigid;
  model.gravity_m_s2 = fj::spatial::Vec3<double>(0, 0, -s.gravity_m_s2);
  const auto vec = [](const std::vector<double>& v) {
    Vector out;
    for (int i = 0; i < N; ++i) out(i) = v[static_cast<std::size_t>(i)];
    return out;
  };
  model.stiffness_Nm_per_rad = vec(s.stiffness_Nm_per_rad);
  const double T = log.period_s();
  fj::InteractionOptions<double, N> o;
  o.observer.period_s = T;
  o.observer.gain_per_s = vec(s.gain_per_s);
  o.observer.contact_threshold_Nm = vec(s.contact_Nm);
  o.observer.collision_threshold_Nm = vec(s.collision_Nm);
  if (const fj::ConfigStatus st = model.validate(); !st.ok())
    throw UsageError(std::string(st.field) + ": " + fj::describe(st.error) + " (from the URDF, --model or the K given)");
  if (!o.valid())
    throw UsageError("observer options: need gains K_O > 0 with K_O T <= 1 (T = " + std::to_string(T) +
                     " s from the log's t) and 0 < contact <= collision thresholds");
  constexpr int kMaxEvents = 4096;
  auto monitor = std::make_unique<fj::InteractionMonitor<fj::SerialChain<double, N>, kMaxEvents>>(model, o);
  const Eigen::MatrixXd dql = velocities(log.ql_rad, T, s), dqm = velocities(log.qm_rad, T, s);
  Replay out;
  out.r_Nm = Eigen::MatrixXd::Zero(log.samples(), N);
  out.level.assign(static_cast<std::size_t>(log.samples()), 0);
  while (out.start < log.samples() && log.t_s(out.start) < s.start_s) ++out.start;
  if (out.start == log.samples()) throw UsageError("--start-s: after the log's last sample");
  for (Eigen::Index k = out.start; k < log.samples(); ++k) {
    const fj::JointMeasurement<double, N> y{log.ql_rad.row(k).transpose(), dql.row(k).transpose(),
                                            log.qm_rad.row(k).transpose(), dqm.row(k).transpose()};
    (void)monitor->react(y, Vector::Zero(), static_cast<fj::Tick>(k));
    out.r_Nm.row(k) = monitor->residual().transpose();
    out.level[static_cast<std::size_t>(k)] = static_cast<int>(monitor->level());
  }
  for (int e = 0; e < monitor->event_count(); ++e) out.events.push_back(monitor->event(e));
  out.dropped = monitor->events_dropped();
  return out;
}

std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  namespace id = fj::sim::identify;
  CLI::App app{"fj-collision: the momentum observer offline, on a recorded log"};
  std::string robot_path, log_path, model_path, scenario_path, out_path, events_path, velocity = "estimator";
  Settings s;
  std::vector<double> k_opt, gain_opt, contact_opt, collision_opt;
  double gravity_opt = NAN, bandwidth_opt = NAN;
  app.add_option("--robot", robot_path, "URDF of the arm (its rigid body: M, C, g)")->required();
  app.add_option("--log", log_path, "CSV log with columns t, ql_i, qm_i, tau_i (fj-identify's; fj-sim's trace.csv)")
      ->required();
  auto* model_o = app.add_option("--model", model_path, "model.json of fj-identify: K (stiffness_Nm_per_rad), gravity_m_s2");
  auto* sc_o = app.add_option("--scenario", scenario_path,
                              "a scenario or summary.json: K, gravity, the interaction gains and thresholds, the "
                              "estimator's bandwidth");
  model_o->excludes(sc_o);
  app.add_option("--stiffness-Nm-per-rad", k_opt, "K per joint (overrides --model/--scenario)")->delimiter(',');
  app.add_option("--gravity-m-s2", gravity_opt, "gravity along -z of the URDF's base frame (default 9.81)");
  app.add_option("--observer-gain-per-s", gain_opt, "K_O per joint or one for all [1/s] (default 50)")->delimiter(',');
  app.add_option("--contact-threshold-Nm", contact_opt, "contact level per joint or one for all (default 2)")
      ->delimiter(',');
  app.add_option("--collision-threshold-Nm", collision_opt, "collision level per joint or one for all (default 4)")
      ->delimiter(',');
  app.add_option("--velocity", velocity,
                 "link and motor velocities: estimator (the loop's tracking loop, default) or central (differences)")
      ->check(CLI::IsMember({"estimator", "central"}));
  app.add_option("--estimator-bandwidth-rad-s", bandwidth_opt, "the estimator's bandwidth (default the loop's, 250)");
  app.add_option("--start-s", s.start_s, "start the observer at this time (the arm free there; default the first row)");
  app.add_option("--out", out_path, "write r per sample here instead of stdout");
  app.add_option("--events", events_path, "write the events here instead of the end of stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "fj-collision: " << e.what() << "\n";
    return 2;
  }
  try {
    const fj::sim::ChainDescription robot = fj::sim::load_urdf_chain(robot_path);
    const int n = robot.dof();
    if (!model_path.empty()) read_model_json(model_path, n, s);
    if (!scenario_path.empty()) read_scenario(scenario_path, n, s);
    if (!k_opt.empty()) s.stiffness_Nm_per_rad = k_opt;
    if (s.stiffness_Nm_per_rad.empty())
      throw UsageError("no joint stiffness: give --model model.json, --scenario FILE or --stiffness-Nm-per-rad");
    s.stiffness_Nm_per_rad = per_joint(s.stiffness_Nm_per_rad, n, "stiffness_Nm_per_rad");
    if (!gain_opt.empty()) s.gain_per_s = gain_opt;
    if (!contact_opt.empty()) s.contact_Nm = contact_opt;
    if (!collision_opt.empty()) s.collision_Nm = collision_opt;
    // The firmware's defaults (MomentumObserverOptions).
    const fj::MomentumObserverOptions<double, 1> d;
    if (s.gain_per_s.empty()) s.gain_per_s = {d.gain_per_s(0)};
    if (s.contact_Nm.empty()) s.contact_Nm = {d.contact_threshold_Nm(0)};
    if (s.collision_Nm.empty()) s.collision_Nm = {d.collision_threshold_Nm(0)};
    s.gain_per_s = per_joint(s.gain_per_s, n, "--observer-gain-per-s");
    s.contact_Nm = per_joint(s.contact_Nm, n, "--contact-threshold-Nm");
    s.collision_Nm = per_joint(s.collision_Nm, n, "--collision-threshold-Nm");
    if (!std::isnan(gravity_opt)) s.gravity_m_s2 = gravity_opt;
    if (!std::isfinite(s.gravity_m_s2)) throw UsageError("--gravity-m-s2: not finite");
    if (!std::isnan(bandwidth_opt)) s.bandwidth_rad_s = bandwidth_opt;
    s.central = velocity == "central";

    const id::JointLog log = id::read_log_csv(log_path, n, 3);
    if (!s.central && !(s.bandwidth_rad_s > 0 && s.bandwidth_rad_s * log.period_s() <= 0.5))
      throw UsageError("--estimator-bandwidth-rad-s: need w > 0 and w T <= 0.5 (T = " + g(log.period_s()) +
                       " s), as the loop");
    const Replay r = fj::sim::with_chain(robot, [&](const auto& chain) {
      constexpr int N = std::remove_cvref_t<decltype(chain)>::kDof;
      return replay<N>(chain, log, s);
    });

    std::ofstream out_file, events_file;
    if (!out_path.empty()) {
      out_file.open(out_path);
      if (!out_file) throw UsageError(out_path + ": cannot write");
    }
    if (!events_path.empty()) {
      events_file.open(events_path);
      if (!events_file) throw UsageError(events_path + ": cannot write");
    }
    std::ostream& out = out_path.empty() ? std::cout : out_file;
    out << "t";
    for (int i = 1; i <= n; ++i) out << ",r_" << i;
    out << ",contact_level\n";
    for (Eigen::Index k = 0; k < log.samples(); ++k) {
      out << g(log.t_s(k));
      for (int i = 0; i < n; ++i) out << ',' << g(r.r_Nm(k, i));
      out << ',' << r.level[static_cast<std::size_t>(k)] << '\n';
    }
    std::ostream& ev = events_path.empty() ? std::cout : events_file;
    if (events_path.empty()) ev << '\n';
    ev << "t_s,joint,level\n";
    int collisions = 0;
    double first_collision_s = NAN;
    int first_joint = -1;
    for (const fj::InteractionEvent& e : r.events) {
      const double t = log.t_s(static_cast<Eigen::Index>(e.tick));
      ev << g(t) << ',' << int(e.joint) << ',' << fj::describe(e.level) << '\n';
      if (e.level == fj::ContactLevel::kCollision && collisions++ == 0) {
        first_collision_s = t;
        first_joint = e.joint;
      }
    }
    std::fprintf(stderr, "fj-collision: %s, %d joints, %lld samples at %.6g s, observer from t = %.6g s, %s velocity; %zu events%s",
                 log_path.c_str(), n, static_cast<long long>(log.samples()), log.period_s(), log.t_s(r.start),
                 s.central ? "central-difference" : "estimated", r.events.size(),
                 r.dropped ? (" (" + std::to_string(r.dropped) + " more dropped)").c_str() : "");
    if (collisions > 0)
      std::fprintf(stderr, ", first collision at t = %.6g s on joint %d (0-based)\n", first_collision_s, first_joint);
    else
      std::fprintf(stderr, ", no collision\n");
  } catch (const id::LogError& e) {
    std::cerr << "fj-collision: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fj-collision: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
