// fj-excite: an excitation trajectory for identifying an arm (docs/identification.md):
//   fj-excite --robot ARM.urdf --period S --harmonics H --out FILE [limits] [--evaluations N]
// A finite Fourier series per joint (fj/trajectory/fourier_series.hpp; Swevers et al. 1997),
// q_i(t) = q0_i + sum_l a_il/(l w) sin(l w t) - b_il/(l w) cos(l w t), w = 2 pi / S, that starts
// and ends every period at rest: q = q0 and dq = ddq = d3q = 0 at t = 0 (and so at t = S):
//   sum_l a_il = 0, sum_l l^2 a_il = 0, sum_l b_il / l = 0, sum_l l b_il = 0
// (the link at rest to third order, the motor, qm' = q' + tau'/K, at rest too). The coefficients
// are searched in the null space of these constraints by NLopt's COBYLA, minimising the
// condition number of the stacked identification regressor (identification_regressor.hpp: the
// link base-parameter rows and per joint the motor rows [qm - q, qm'', sign qm', qm'] for K, J,
// Fc, Fv; each column scaled to unit norm) on a grid of --samples points per period, subject to:
//   position within [lower, upper] (the URDF's, or tighter --lower-rad/--upper-rad; a continuous
//   joint: q0 +- pi), velocity within the URDF's or --max-velocity-rad-s, acceleration within
//   --max-acceleration-rad-s2 (none by default), and the motor torque tau_link + J qm'' within the
//   URDF's effort or --max-effort-Nm (tau_link by the rigid inverse dynamics of the URDF; J from
//   --motor-inertia-kgm2, 0 by default; qm = q + tau_link / K with --stiffness-Nm-per-rad, else
//   qm = q). The limits are checked again on a grid 8 times finer; the result is scaled down if
//   it misses one there. The start point is a seeded random guess scaled to half of each limit's
//   headroom above the arm at rest at q0 (gravity at q0 uses part of the effort); its condition
//   number is printed beside the optimised one.
// Writes FILE: a scenario's `trajectory:` section (type: fourier), to paste; prints one JSON
// object on stdout (condition numbers, evaluations, the peak use of each limit).
// Bad input (missing URDF, period not > 0, harmonics outside 3..8, wrong list lengths, q0
// outside the limits, a limit below the torque at rest) exits 2 with one line on stderr.
#include <nlopt.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fj/sim/robots/base_parameters.hpp"
#include "fj/sim/robots/chain_description.hpp"
#include "fj/sim/robots/identification_regressor.hpp"
#include "fj/trajectory/fourier_series.hpp"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Options {
  std::string robot, out;
  double period_s = 0;
  int harmonics = 0;
  int samples = 100;
  int evaluations = 1500;
  unsigned seed = 1;
  bool allow_inconsistent = false;
  std::vector<double> q0_rad, lower_rad, upper_rad, max_velocity_rad_s, max_acceleration_rad_s2, max_effort_Nm,
      motor_inertia_kgm2, stiffness_Nm_per_rad;
};

// A per-joint option: empty (fallback), one value (every joint) or n values.
std::vector<double> per_joint(const std::vector<double>& v, int n, double fallback, const char* name) {
  if (v.empty()) return std::vector<double>(static_cast<std::size_t>(n), fallback);
  if (v.size() == 1) return std::vector<double>(static_cast<std::size_t>(n), v[0]);
  if (static_cast<int>(v.size()) != n)
    throw std::runtime_error(std::string("--") + name + ": " + std::to_string(v.size()) + " values for " +
                             std::to_string(n) + " joints (give 1 or " + std::to_string(n) + ")");
  for (double x : v)
    if (std::isnan(x)) throw std::runtime_error(std::string("--") + name + ": a value is not a number");
  return v;
}

struct Limits {
  std::vector<double> lower, upper, velocity, acceleration, effort, J, K;  // K: inf = rigid
};

template <int N>
class Problem {
 public:
  using Series = fj::FourierSeries<double, N>;
  Problem(const fj::SerialChain<double, N>& chain, const Limits& lim, std::vector<double> q0, double period_s,
          int harmonics, int samples)
      : chain_(chain), base_(fj::sim::base_parameters(chain)), lim_(lim), q0_(std::move(q0)), period_s_(period_s),
        L_(harmonics), samples_(samples) {
    // Orthonormal null-space bases of the rest constraints.
    Eigen::MatrixXd Ca(2, L_), Cb(2, L_);
    for (int l = 1; l <= L_; ++l) {
      Ca(0, l - 1) = 1.0;
      Ca(1, l - 1) = double(l) * l;
      Cb(0, l - 1) = 1.0 / l;
      Cb(1, l - 1) = l;
    }
    Na_ = Eigen::JacobiSVD<Eigen::MatrixXd>(Ca, Eigen::ComputeFullV).matrixV().rightCols(L_ - 2);
    Nb_ = Eigen::JacobiSVD<Eigen::MatrixXd>(Cb, Eigen::ComputeFullV).matrixV().rightCols(L_ - 2);
    rest_use_ = evaluate(std::vector<double>(static_cast<std::size_t>(variables()), 0.0), 1, false).use;
    for (double& r : rest_use_) r = std::min(r, 1.0 - 1e-9);  // at the limit: refused by the caller's check
  }

  int variables() const { return N * 2 * (L_ - 2); }
  int constraints() const { return 5 * N; }  // per joint: upper, lower, velocity, acceleration, effort
  int base_count() const { return base_.count(); }

  Series series(const std::vector<double>& x) const {
    Series f;
    f.period_s = period_s_;
    f.harmonics = L_;
    const int m = L_ - 2;
    for (int i = 0; i < N; ++i) {
      f.q0_rad(i) = q0_[static_cast<std::size_t>(i)];
      const Eigen::Map<const Eigen::VectorXd> za(x.data() + 2 * m * i, m), zb(x.data() + 2 * m * i + m, m);
      const Eigen::VectorXd a = Na_ * za, b = Nb_ * zb;
      for (int l = 0; l < L_; ++l) {
        f.a_rad_s(i, l) = a(l);
        f.b_rad_s(i, l) = b(l);
      }
    }
    return f;
  }

  struct Evaluation {
    double cond = kInf;
    std::vector<double> use;  // per constraint: value / limit (<= 1 within)
  };

  // The condition number (on `samples` points) and each limit's use (on samples * refine).
  Evaluation evaluate(const std::vector<double>& x, int refine = 1, bool with_cond = true) const {
    const Series f = series(x);
    const int S = samples_ * refine;
    std::vector<fj::Vec<double, N>> q(static_cast<std::size_t>(S)), dq(q), ddq(q), tau(q);
    for (int s = 0; s < S; ++s) {
      const auto k = static_cast<std::size_t>(s);
      const fj::TrajectorySample<double, N> d = f.sample(period_s_ * s / S);
      q[k] = d.q_rad;
      dq[k] = d.dq_rad_s;
      ddq[k] = d.ddq_rad_s2;
      tau[k] = chain_.template dynamics<double>(q[k], dq[k], dq[k], ddq[k], true);
    }
    // The motor side: qm = q + tau / K, its derivatives by circular central differences.
    const double h = period_s_ / S;
    Evaluation e;
    e.use.assign(static_cast<std::size_t>(constraints()), 0.0);
    std::vector<Eigen::MatrixXd> blocks;
    if (with_cond) blocks.push_back(fj::sim::stacked_base_regressor(chain_, base_, q, dq, ddq));
    for (int i = 0; i < N; ++i) {
      const auto u = static_cast<std::size_t>(i);
      const double K = lim_.K[u];
      Eigen::VectorXd defl(S), dqm(S), ddqm(S);
      double pos_up = 0, pos_lo = 0, vel = 0, acc = 0, eff = 0;
      for (int s = 0; s < S; ++s) {
        const auto k = static_cast<std::size_t>(s);
        const auto kp = static_cast<std::size_t>((s + 1) % S), km = static_cast<std::size_t>((s + S - 1) % S);
        const double t_i = tau[k](i);
        const double dtau = (tau[kp](i) - tau[km](i)) / (2 * h);
        const double d2tau = (tau[kp](i) - 2 * t_i + tau[km](i)) / (h * h);
        defl(s) = std::isfinite(K) ? t_i / K : t_i;  // the column's scale does not matter
        dqm(s) = dq[k](i) + (std::isfinite(K) ? dtau / K : 0.0);
        ddqm(s) = ddq[k](i) + (std::isfinite(K) ? d2tau / K : 0.0);
        const double qi = q[k](i);
        pos_up = std::max(pos_up, (qi - q0_[u]) / (lim_.upper[u] - q0_[u]));
        pos_lo = std::max(pos_lo, (q0_[u] - qi) / (q0_[u] - lim_.lower[u]));
        vel = std::max(vel, std::fabs(dq[k](i)) / lim_.velocity[u]);
        acc = std::max(acc, std::fabs(ddq[k](i)) / lim_.acceleration[u]);
        eff = std::max(eff, std::fabs(t_i + lim_.J[u] * ddqm(s)) / lim_.effort[u]);
      }
      e.use[static_cast<std::size_t>(5 * i + 0)] = pos_up;
      e.use[static_cast<std::size_t>(5 * i + 1)] = pos_lo;
      e.use[static_cast<std::size_t>(5 * i + 2)] = vel;
      e.use[static_cast<std::size_t>(5 * i + 3)] = acc;
      e.use[static_cast<std::size_t>(5 * i + 4)] = eff;
      if (with_cond) blocks.push_back(fj::sim::motor_regressor(defl, ddqm, dqm));
    }
    if (with_cond) e.cond = fj::sim::block_condition_number(blocks);
    return e;
  }

  static double max_use(const Evaluation& e) { return *std::max_element(e.use.begin(), e.use.end()); }

  // The largest use of a limit's headroom above the arm at rest at q0: (use - rest) / (1 - rest)
  // per limit, rest the use with every coefficient 0 (0 but for the effort, which gravity at q0
  // uses). A trajectory scaled towards 0 takes it towards 0, so a target in (0, 1] is reachable
  // whenever the rest is within the limits; measured against the use itself, the paper arm with
  // --max-effort-Nm 15 could not be scaled to half its effort: gravity at q0 = 0 alone uses 0.53.
  double max_headroom_use(const Evaluation& e) const {
    double m = -kInf;
    for (std::size_t c = 0; c < e.use.size(); ++c) m = std::max(m, (e.use[c] - rest_use_[c]) / (1.0 - rest_use_[c]));
    return m;
  }

  // x scaled down until every limit's headroom use is at most `target` on the fine grid (the
  // torque is not linear in the scale: repeated). target 1 is the limits themselves.
  std::vector<double> scaled_into_limits(std::vector<double> x, double target) const {
    for (int it = 0; it < 30; ++it) {
      const double m = max_headroom_use(evaluate(x, 8, false));
      if (m <= target) return x;
      const double f = std::min(0.99, target / m);
      for (double& v : x) v *= f;
    }
    throw std::runtime_error("cannot scale the trajectory into the limits (is a limit below the torque at rest?)");
  }

 private:
  const fj::SerialChain<double, N>& chain_;
  fj::sim::BaseParameters base_;
  Limits lim_;
  std::vector<double> q0_;
  double period_s_;
  int L_, samples_;
  Eigen::MatrixXd Na_, Nb_;
  std::vector<double> rest_use_;  // each limit's use at rest at q0 (< 1: checked before)
};

template <int N>
struct NloptContext {
  const Problem<N>* p = nullptr;
  int evaluations = 0;
  std::vector<double> last_x;
  typename Problem<N>::Evaluation last;
  const typename Problem<N>::Evaluation& at(const double* x, unsigned n) {
    if (last_x.size() != n || !std::equal(last_x.begin(), last_x.end(), x)) {
      last_x.assign(x, x + n);
      last = p->evaluate(last_x);
      ++evaluations;
    }
    return last;
  }
};

template <int N>
double objective(unsigned n, const double* x, double* grad, void* data) {
  if (grad != nullptr) return 0;  // derivative-free only
  auto* c = static_cast<NloptContext<N>*>(data);
  const double cond = c->at(x, n).cond;
  return std::isfinite(cond) ? std::log(cond) : 50.0;
}

template <int N>
void constraint(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  (void)grad;
  auto* c = static_cast<NloptContext<N>*>(data);
  const auto& e = c->at(x, n);
  for (unsigned j = 0; j < m; ++j) result[j] = e.use[j] - 1.0;
}

std::string list(const Eigen::RowVectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    char b[32];
    std::snprintf(b, sizeof b, "%.10g", v(i));
    s += (i ? ", " : "") + std::string(b);
  }
  return s + "]";
}

template <int N>
nlohmann::json run(const fj::SerialChain<double, N>& chain, const fj::sim::ChainDescription& d, const Options& o,
                   const std::string& command) {
  Limits lim;
  lim.lower = per_joint(o.lower_rad, N, -kInf, "lower-rad");
  lim.upper = per_joint(o.upper_rad, N, kInf, "upper-rad");
  lim.velocity = per_joint(o.max_velocity_rad_s, N, kInf, "max-velocity-rad-s");
  lim.acceleration = per_joint(o.max_acceleration_rad_s2, N, kInf, "max-acceleration-rad-s2");
  lim.effort = per_joint(o.max_effort_Nm, N, kInf, "max-effort-Nm");
  lim.J = per_joint(o.motor_inertia_kgm2, N, 0.0, "motor-inertia-kgm2");
  lim.K = per_joint(o.stiffness_Nm_per_rad, N, kInf, "stiffness-Nm-per-rad");
  std::vector<double> q0 = per_joint(o.q0_rad, N, kInf, "q0-rad");
  for (int i = 0; i < N; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const std::string j = "joint '" + d.joint_names[u] + "'";
    lim.lower[u] = std::max(lim.lower[u], d.position_lower_rad[u]);
    lim.upper[u] = std::min(lim.upper[u], d.position_upper_rad[u]);
    if (d.velocity_limit_rad_s[u] > 0) lim.velocity[u] = std::min(lim.velocity[u], d.velocity_limit_rad_s[u]);
    if (d.effort_limit_Nm[u] > 0) lim.effort[u] = std::min(lim.effort[u], d.effort_limit_Nm[u]);
    if (!std::isfinite(q0[u]))
      q0[u] = std::isfinite(lim.lower[u]) && std::isfinite(lim.upper[u]) ? 0.5 * (lim.lower[u] + lim.upper[u])
              : std::isfinite(lim.lower[u])                              ? lim.lower[u] + M_PI
              : std::isfinite(lim.upper[u])                              ? lim.upper[u] - M_PI
                                                                         : 0.0;
    // A joint without position limits turns at most half a turn either way.
    if (!std::isfinite(lim.lower[u])) lim.lower[u] = q0[u] - M_PI;
    if (!std::isfinite(lim.upper[u])) lim.upper[u] = q0[u] + M_PI;
    if (!(q0[u] > lim.lower[u] && q0[u] < lim.upper[u]))
      throw std::runtime_error(j + ": q0 " + std::to_string(q0[u]) + " rad is not inside its position limits [" +
                               std::to_string(lim.lower[u]) + ", " + std::to_string(lim.upper[u]) + "]");
    if (!(lim.velocity[u] > 0) || !std::isfinite(lim.velocity[u]))
      throw std::runtime_error(j + ": no velocity limit (the URDF has none): give --max-velocity-rad-s");
    if (!(lim.acceleration[u] > 0)) throw std::runtime_error("--max-acceleration-rad-s2: must be > 0");
    if (!(lim.effort[u] > 0)) throw std::runtime_error("--max-effort-Nm: must be > 0");
    if (!(lim.J[u] >= 0) || !std::isfinite(lim.J[u])) throw std::runtime_error("--motor-inertia-kgm2: must be >= 0");
    if (!(lim.K[u] > 0)) throw std::runtime_error("--stiffness-Nm-per-rad: must be > 0");
  }
  const Problem<N> p(chain, lim, q0, o.period_s, o.harmonics, o.samples);
  // The torque at rest (gravity at q0) must be within the effort limits.
  {
    fj::Vec<double, N> qv;
    for (int i = 0; i < N; ++i) qv(i) = q0[static_cast<std::size_t>(i)];
    const fj::Vec<double, N> g = chain.gravity(qv);
    for (int i = 0; i < N; ++i)
      if (std::fabs(g(i)) >= lim.effort[static_cast<std::size_t>(i)])
        throw std::runtime_error("joint '" + d.joint_names[static_cast<std::size_t>(i)] + "': gravity at q0 (" +
                                 std::to_string(g(i)) + " N m) is at or above its effort limit");
  }

  // The start: a seeded random point, scaled to half the limits.
  const int n = p.variables();
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> x0(static_cast<std::size_t>(n));
  for (double& v : x0) v = normal(rng);
  x0 = p.scaled_into_limits(x0, 0.5);
  const auto e0 = p.evaluate(x0);

  NloptContext<N> ctx;
  ctx.p = &p;
  nlopt_opt opt = nlopt_create(NLOPT_LN_COBYLA, static_cast<unsigned>(n));
  nlopt_set_min_objective(opt, objective<N>, &ctx);
  const std::vector<double> tol(static_cast<std::size_t>(p.constraints()), 1e-6);
  nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(p.constraints()), constraint<N>, &ctx, tol.data());
  nlopt_set_maxeval(opt, o.evaluations);
  nlopt_set_xtol_rel(opt, 1e-6);
  std::vector<double> step(static_cast<std::size_t>(n));
  double x0_scale = 0;
  for (double v : x0) x0_scale = std::max(x0_scale, std::fabs(v));
  std::fill(step.begin(), step.end(), 0.3 * x0_scale);
  nlopt_set_initial_step(opt, step.data());
  std::vector<double> x = x0;
  double fmin = 0;
  const nlopt_result rc = nlopt_optimize(opt, x.data(), &fmin);
  nlopt_destroy(opt);
  if (rc < 0 && rc != NLOPT_ROUNDOFF_LIMITED) x = x0;
  // Limits on the fine grid, then never worse than the start.
  x = p.scaled_into_limits(x, 1.0);
  auto e = p.evaluate(x);
  bool kept_start = false;
  if (!(e.cond < e0.cond)) {
    x = x0;
    e = e0;
    kept_start = true;
  }
  const auto fine = p.evaluate(x, 8, false);

  const auto f = p.series(x);
  std::ostringstream y;
  y << "# " << command << "\n"
    << "# Condition number of the stacked identification regressor: " << e.cond << " (start guess " << e0.cond
    << "), " << o.samples << " samples per period.\n"
    << "# Rest (q = q0, dq = ddq = d3q = 0) at t = 0 and every period_s.\n"
    << "trajectory:\n"
    << "  type: fourier\n"
    << "  period_s: " << o.period_s << "\n"
    << "  q0_rad: " << list(Eigen::RowVectorXd(f.q0_rad.transpose())) << "\n"
    << "  a:\n";
  for (int i = 0; i < N; ++i) y << "    - " << list(f.a_rad_s.row(i).head(o.harmonics)) << "\n";
  y << "  b:\n";
  for (int i = 0; i < N; ++i) y << "    - " << list(f.b_rad_s.row(i).head(o.harmonics)) << "\n";
  std::ofstream out(o.out);
  out << y.str();
  if (!out) throw std::runtime_error(o.out + ": cannot write");

  nlohmann::json j;
  j["robot"] = d.name;
  j["joints"] = d.joint_names;
  j["condition_number"] = e.cond;
  j["initial_condition_number"] = e0.cond;
  j["kept_initial_guess"] = kept_start;
  j["evaluations"] = ctx.evaluations;
  j["nlopt_result"] = static_cast<int>(rc);
  j["base_parameters"] = p.base_count();
  j["samples_per_period"] = o.samples;
  nlohmann::json use = nlohmann::json::object();
  const char* kinds[5] = {"position_upper", "position_lower", "velocity", "acceleration", "effort"};
  for (int k = 0; k < 5; ++k) {
    std::vector<double> v;
    for (int i = 0; i < N; ++i) v.push_back(fine.use[static_cast<std::size_t>(5 * i + k)]);
    use[kinds[k]] = v;
  }
  j["limit_use"] = use;  // peak |value| / limit per joint on the fine grid (<= 1)
  j["velocity_limit_rad_s"] = lim.velocity;
  j["effort_limit_Nm"] = lim.effort;
  j["position_lower_rad"] = lim.lower;
  j["position_upper_rad"] = lim.upper;
  j["out"] = o.out;
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fj-excite: an optimised Fourier excitation trajectory for identification, as a scenario fragment"};
  Options o;
  app.add_option("--robot", o.robot, "URDF file of a serial arm (1 to 7 moving joints)")->required();
  app.add_option("--period", o.period_s, "period of the trajectory [s] (the fundamental is 2 pi / period)")->required();
  app.add_option("--harmonics", o.harmonics, "harmonics per joint, 3 to 8")->required();
  app.add_option("--out", o.out, "file to write the scenario's trajectory: section to")->required();
  app.add_option("--q0-rad", o.q0_rad, "rest position per joint (default: the middle of its limits)")->delimiter(',');
  app.add_option("--lower-rad", o.lower_rad, "lower position limit per joint (tighter than the URDF's)")->delimiter(',');
  app.add_option("--upper-rad", o.upper_rad, "upper position limit per joint (tighter than the URDF's)")->delimiter(',');
  app.add_option("--max-velocity-rad-s", o.max_velocity_rad_s, "velocity limit, one or per joint")->delimiter(',');
  app.add_option("--max-acceleration-rad-s2", o.max_acceleration_rad_s2, "acceleration limit, one or per joint")
      ->delimiter(',');
  app.add_option("--max-effort-Nm", o.max_effort_Nm, "motor torque limit, one or per joint")->delimiter(',');
  app.add_option("--motor-inertia-kgm2", o.motor_inertia_kgm2, "J per joint, for the motor torque (default 0)")
      ->delimiter(',');
  app.add_option("--stiffness-Nm-per-rad", o.stiffness_Nm_per_rad, "K per joint, for the motor motion (default rigid)")
      ->delimiter(',');
  app.add_option("--samples", o.samples, "grid points per period for the condition number (default 100)");
  app.add_option("--evaluations", o.evaluations, "optimiser evaluations (default 1500: about 2.4 s for the 7-joint iiwa)");
  app.add_option("--seed", o.seed, "seed of the start guess");
  app.add_flag("--allow-inconsistent", o.allow_inconsistent,
               "load links whose inertial is not physically consistent (warned on stderr)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "fj-excite: %s\n", e.what());
    return 2;
  }
  std::string command = "fj-excite";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  try {
    if (!(o.period_s > 0) || !std::isfinite(o.period_s) || o.period_s > 1e6)
      throw std::runtime_error("--period: must be a number of seconds in (0, 1e6]");
    if (o.harmonics < 3 || o.harmonics > fj::kFourierMaxHarmonics)
      throw std::runtime_error("--harmonics: must be 3 to " + std::to_string(fj::kFourierMaxHarmonics) +
                               " (two of each joint's coefficients are fixed by the rest constraints)");
    if (o.samples < 4 * o.harmonics || o.samples > 100000)
      throw std::runtime_error("--samples: must be at least 4 per harmonic and at most 100000");
    if (o.evaluations < 1) throw std::runtime_error("--evaluations: must be >= 1");
    const fj::sim::ChainDescription d = fj::sim::load_urdf_chain(o.robot, {.allow_inconsistent = o.allow_inconsistent});
    for (const std::string& w : d.warnings) std::fprintf(stderr, "fj-excite: warning: %s: %s\n", o.robot.c_str(), w.c_str());
    const nlohmann::json j =
        fj::sim::with_chain(d, [&](const auto& chain) { return run(chain, d, o, command); });
    std::cout << j.dump(1) << '\n';
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fj-excite: %s\n", e.what());
    return 2;
  }
  return 0;
}
