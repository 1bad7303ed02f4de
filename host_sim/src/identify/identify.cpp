#include "fj/sim/identify/identify.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "fj/sim/identify/filter.hpp"

namespace fj::sim::identify {
namespace {

constexpr const char* kParamNames[spatial::kBodyParams] = {"m",   "mcx", "mcy", "mcz", "Ixx",
                                                           "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};

std::string pct(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g %%", 100.0 * v);
  return b;
}
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

template <int N>
SerialChain<double, N> with_gravity(SerialChain<double, N> c, double g) {
  c.gravity_m_s2 = spatial::Vec3<double>(0.0, 0.0, -g);
  return c;
}

// The base structure and, for each listed sample, the N x r base regressor stacked.
struct LinkRegression {
  BaseParameters base;
  Eigen::MatrixXd Y;  // (samples * N) x r, sample-major
};

LinkRegression link_regression(const ChainDescription& robot, double g, const Eigen::MatrixXd& q,
                               const Eigen::MatrixXd& dq, const Eigen::MatrixXd& ddq,
                               const std::vector<Eigen::Index>& samples) {
  return with_chain(robot, [&](const auto& c0) {
    constexpr int N = std::decay_t<decltype(c0)>::kDof;
    const auto c = with_gravity(c0, g);
    LinkRegression out;
    out.base = base_parameters(c);
    const Eigen::Index S = static_cast<Eigen::Index>(samples.size());
    out.Y.resize(S * N, out.base.count());
    for (Eigen::Index s = 0; s < S; ++s) {
      const Eigen::Index k = samples[static_cast<std::size_t>(s)];
      const Vec<double, N> qk = q.row(k).transpose(), vk = dq.row(k).transpose(), ak = ddq.row(k).transpose();
      const Eigen::MatrixXd y = c.regressor(qk, vk, vk, ak);
      out.Y.middleRows(s * N, N) = out.base.base_regressor(y);
    }
    return out;
  });
}

double smooth_sign(double v, double ve) { return std::tanh(v / ve); }

struct Solution {
  Eigen::VectorXd x, residual;
  Eigen::VectorXd std;  // +inf where a direction the data do not excite enters
  Eigen::MatrixXd cov;
  double condition = 0.0;
};

// Weighted least squares of sqrt(w) A x = sqrt(w) b with unit-norm columns, by SVD; singular
// values below 1e-10 of the largest are dropped (their directions get infinite variance).
Solution solve(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& w) {
  const Eigen::VectorXd sw = w.cwiseSqrt();
  Eigen::MatrixXd Aw = sw.asDiagonal() * A;
  const Eigen::VectorXd bw = sw.cwiseProduct(b);
  Eigen::VectorXd scale(A.cols());
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    const double n = Aw.col(j).norm();
    scale(j) = n > 0.0 ? 1.0 / n : 1.0;
  }
  Aw = Aw * scale.asDiagonal();
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(Aw, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double smax = sv(0);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(sv.size());
  for (Eigen::Index j = 0; j < sv.size(); ++j)
    if (sv(j) > 1e-10 * smax) inv(j) = 1.0 / sv(j);
  const Eigen::VectorXd y = svd.matrixV() * inv.asDiagonal() * (svd.matrixU().transpose() * bw);
  Solution s;
  s.x = scale.cwiseProduct(y);
  s.residual = A * s.x - b;
  const double dof = std::max<double>(1.0, double(A.rows() - A.cols()));
  const double sigma2 = (sw.cwiseProduct(s.residual)).squaredNorm() / dof;
  const Eigen::MatrixXd Vi = svd.matrixV() * inv.asDiagonal();
  s.cov = sigma2 * scale.asDiagonal() * (Vi * Vi.transpose()) * scale.asDiagonal();
  s.std = s.cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  for (Eigen::Index j = 0; j < sv.size(); ++j) {
    if (inv(j) != 0.0) continue;
    for (Eigen::Index i = 0; i < A.cols(); ++i)
      if (std::abs(svd.matrixV()(i, j)) > 1e-6) s.std(i) = std::numeric_limits<double>::infinity();
  }
  s.condition = sv(sv.size() - 1) > 0.0 ? smax / sv(sv.size() - 1) : std::numeric_limits<double>::infinity();
  return s;
}

Estimate judge(double value, double std, double max_rel, bool may_be_zero) {
  Estimate e{value, std, false, {}};
  if (!std::isfinite(std)) {
    e.reason = "not excited: the data leave it undetermined (its column lies in the regressor's null space)";
  } else if (may_be_zero && std::abs(value) < 3.0 * std) {
    e.reason = "not distinguishable from zero: |estimate| " + num(std::abs(value)) + " < 3 std (" + num(3.0 * std) + ")";
  } else if (std > max_rel * std::abs(value)) {
    e.reason = "relative std " + pct(std / std::abs(value)) + " exceeds " + pct(max_rel);
  } else if (may_be_zero && value < 0.0) {
    e.reason = "estimate " + num(value) + " is negative (friction only dissipates)";
  } else {
    e.identified = true;
  }
  return e;
}

}  // namespace

IdentifyResult identify(const ChainDescription& robot, const JointLog& log, const IdentifyOptions& opt) {
  const int N = robot.dof();
  if (log.joints() != N)
    throw LogError("the log has " + std::to_string(log.joints()) + " joints, the robot " + std::to_string(N));
  const Eigen::Index n = log.samples();
  const double dt = log.period_s();
  const double fs = 1.0 / dt;
  if (!(opt.cutoff_hz > 0.0) || !(opt.cutoff_hz < 0.4 * fs))
    throw LogError("cut-off " + num(opt.cutoff_hz) + " Hz: must be > 0 and below 0.4 of the log's sample rate (" +
                   num(fs) + " Hz)");
  if (!(opt.torque_delay_s >= 0.0) || !std::isfinite(opt.torque_delay_s))
    throw LogError("torque delay must be >= 0 and finite");

  // No excitation at all: no motor moving by more than 1 mrad.
  const Eigen::VectorXd range = log.qm_rad.colwise().maxCoeff() - log.qm_rad.colwise().minCoeff();
  if (range.maxCoeff() < 1e-3)
    throw LogError("no excitation: no joint's motor position moves by more than 1e-3 rad (largest range " +
                   num(range.maxCoeff()) + " rad)");

  // The torque that acts at t_k was commanded at t_k - delay (linear interpolation).
  const double delay_s = opt.torque_delay_s + (opt.torque_zero_order_hold ? 0.5 * dt : 0.0);
  Eigen::MatrixXd tau = log.tau_Nm;
  const Eigen::Index shift = static_cast<Eigen::Index>(std::ceil(delay_s / dt - 1e-9));
  if (delay_s > 0.0) {
    for (Eigen::Index k = 0; k < n; ++k) {
      const double idx = (log.t_s(k) - delay_s - log.t_s(0)) / dt;
      if (idx < 0.0) {
        tau.row(k) = log.tau_Nm.row(0);
        continue;
      }
      const Eigen::Index i0 = std::min<Eigen::Index>(static_cast<Eigen::Index>(std::floor(idx)), n - 1);
      const Eigen::Index i1 = std::min<Eigen::Index>(i0 + 1, n - 1);
      const double f = idx - double(i0);
      tau.row(k) = (1.0 - f) * log.tau_Nm.row(i0) + f * log.tau_Nm.row(i1);
    }
  }

  const ZeroPhaseLowpass lp{opt.cutoff_hz, fs};
  const Eigen::MatrixXd ql = lp.apply(log.ql_rad), qm = lp.apply(log.qm_rad), tauf = lp.apply(tau);
  const Eigen::MatrixXd dql = first_derivative(ql, dt), ddql = second_derivative(ql, dt);
  const Eigen::MatrixXd dqm = first_derivative(qm, dt), ddqm = second_derivative(qm, dt);

  IdentifyResult r;
  r.joints = N;
  r.sample_period_s = dt;
  r.edge_samples = lp.edge_samples();
  r.decimation = std::max(1, static_cast<int>(std::floor(fs / (5.0 * opt.cutoff_hz))));
  std::vector<Eigen::Index> samples;
  for (Eigen::Index k = shift + r.edge_samples; k < n - r.edge_samples; k += r.decimation) samples.push_back(k);
  r.rows_used = static_cast<Eigen::Index>(samples.size());

  const LinkRegression lr = link_regression(robot, opt.gravity_m_s2, ql, dql, ddql, samples);
  const int nb = lr.base.count();
  const int nf = opt.link_friction ? 6 : 4;  // per-joint parameter groups: K, J, Fc, Fv [, Fcl, Fvl]
  const Eigen::Index P = nb + nf * N;
  const Eigen::Index min_rows = std::max<Eigen::Index>(50, P);
  if (r.rows_used < min_rows)
    throw LogError("too short: " + std::to_string(r.rows_used) + " usable samples after dropping " +
                   std::to_string(r.edge_samples) + " edge samples at each end and keeping every " +
                   std::to_string(r.decimation) + "th (at the " + num(opt.cutoff_hz) + " Hz cut-off); at least " +
                   std::to_string(min_rows) + " needed");
  auto col_K = [&](int i) { return nb + i; };
  auto col_J = [&](int i) { return nb + N + i; };
  auto col_Fc = [&](int i) { return nb + 2 * N + i; };
  auto col_Fv = [&](int i) { return nb + 3 * N + i; };
  auto col_Fcl = [&](int i) { return nb + 4 * N + i; };
  auto col_Fvl = [&](int i) { return nb + 5 * N + i; };

  std::vector<int> block;
  std::vector<Eigen::Index> row_sample;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(r.rows_used * 2 * N, P);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(A.rows());
  Eigen::Index row = 0;
  for (Eigen::Index s = 0; s < r.rows_used; ++s) {
    const Eigen::Index k = samples[static_cast<std::size_t>(s)];
    for (int i = 0; i < N; ++i) {
      const double d = qm(k, i) - ql(k, i);
      A.block(row, 0, 1, nb) = lr.Y.row(s * N + i);
      A(row, col_K(i)) = -d;
      if (opt.link_friction) {
        A(row, col_Fcl(i)) = smooth_sign(dql(k, i), opt.smoothing_velocity_rad_s);
        A(row, col_Fvl(i)) = dql(k, i);
      }
      block.push_back(i);
      row_sample.push_back(k);
      ++row;
    }
    for (int i = 0; i < N; ++i) {
      if (std::abs(dqm(k, i)) < opt.min_motor_velocity_rad_s) continue;
      A(row, col_K(i)) = qm(k, i) - ql(k, i);
      A(row, col_J(i)) = ddqm(k, i);
      A(row, col_Fc(i)) = smooth_sign(dqm(k, i), opt.smoothing_velocity_rad_s);
      A(row, col_Fv(i)) = dqm(k, i);
      b(row) = tauf(k, i);
      block.push_back(N + i);
      row_sample.push_back(k);
      ++row;
    }
  }
  A.conservativeResize(row, Eigen::NoChange);
  b.conservativeResize(row);

  // Step 1: ordinary least squares; step 2: each block weighted by its inverse residual variance.
  Solution sol = solve(A, b, Eigen::VectorXd::Ones(row));
  std::vector<double> ss(static_cast<std::size_t>(2 * N), 0.0);
  std::vector<double> cnt(static_cast<std::size_t>(2 * N), 0.0);
  for (Eigen::Index j = 0; j < row; ++j) {
    ss[static_cast<std::size_t>(block[static_cast<std::size_t>(j)])] += sol.residual(j) * sol.residual(j);
    cnt[static_cast<std::size_t>(block[static_cast<std::size_t>(j)])] += 1.0;
  }
  Eigen::VectorXd w(row);
  for (Eigen::Index j = 0; j < row; ++j) {
    const std::size_t bl = static_cast<std::size_t>(block[static_cast<std::size_t>(j)]);
    const double var = cnt[bl] > 0 ? ss[bl] / cnt[bl] : 1.0;
    w(j) = var > 0.0 ? 1.0 / var : 1.0;
  }
  // A block fitted exactly (noise-free data) must not dominate by 1/0: floor the variance at
  // 1e-12 of the largest.
  const double wmin = w.minCoeff();
  w = w.cwiseMin(wmin * 1e12);
  sol = solve(A, b, w);
  r.condition_number = sol.condition;

  r.link_residual_rms_Nm = Eigen::VectorXd::Zero(N);
  r.motor_residual_rms_Nm = Eigen::VectorXd::Zero(N);
  std::fill(ss.begin(), ss.end(), 0.0);
  std::fill(cnt.begin(), cnt.end(), 0.0);
  for (Eigen::Index j = 0; j < row; ++j) {
    ss[static_cast<std::size_t>(block[static_cast<std::size_t>(j)])] += sol.residual(j) * sol.residual(j);
    cnt[static_cast<std::size_t>(block[static_cast<std::size_t>(j)])] += 1.0;
  }
  for (int i = 0; i < N; ++i) {
    const std::size_t li = static_cast<std::size_t>(i), mi = static_cast<std::size_t>(N + i);
    r.link_residual_rms_Nm(i) = cnt[li] > 0 ? std::sqrt(ss[li] / cnt[li]) : 0.0;
    r.motor_residual_rms_Nm(i) =
        cnt[mi] > 0 ? std::sqrt(ss[mi] / cnt[mi]) : std::numeric_limits<double>::quiet_NaN();
  }

  const double count_rad = 2.0 * M_PI / opt.link_counts_per_rev;
  r.deflection_rms_counts = Eigen::VectorXd::Zero(N);
  r.tau_rms_Nm = Eigen::VectorXd::Zero(N);
  for (Eigen::Index k : samples) {
    r.deflection_rms_counts += (log.qm_rad.row(k) - log.ql_rad.row(k)).transpose().cwiseAbs2();
    r.tau_rms_Nm += tauf.row(k).transpose().cwiseAbs2();
  }
  r.deflection_rms_counts = (r.deflection_rms_counts / double(r.rows_used)).cwiseSqrt() / count_rad;
  r.tau_rms_Nm = (r.tau_rms_Nm / double(r.rows_used)).cwiseSqrt();

  const double mr = opt.max_relative_std;
  for (int i = 0; i < N; ++i) {
    Estimate k = judge(sol.x(col_K(i)), sol.std(col_K(i)), mr, false);
    if (r.deflection_rms_counts(i) < opt.min_deflection_counts) {
      k.identified = false;
      k.reason = "the spring's deflection stays within " + num(r.deflection_rms_counts(i)) +
                 " link-encoder counts rms (fewer than " + num(opt.min_deflection_counts) + ")";
    } else if (k.identified && !(k.value > 0.0)) {
      k.identified = false;
      k.reason = "estimate " + num(k.value) + " is not positive";
    }
    r.stiffness_Nm_per_rad.push_back(k);
    Estimate j = judge(sol.x(col_J(i)), sol.std(col_J(i)), mr, false);
    if (r.deflection_rms_counts(i) < opt.min_deflection_counts) {
      // The deflection is below the link encoder's resolution, so K d is not measured and J
      // absorbs the link inertia the spring carries (measured on the iiwa's joint 7, 0.3 counts
      // rms: J 6 % high at 0.2 % std).
      j.identified = false;
      j.reason = "not separable from the link's inertia: the spring's deflection stays within " +
                 num(r.deflection_rms_counts(i)) + " link-encoder counts rms (fewer than " +
                 num(opt.min_deflection_counts) + "), so K is not identified";
    } else if (cnt[static_cast<std::size_t>(N + i)] == 0) {
      j.identified = false;
      j.reason = "the motor never moves faster than " + num(opt.min_motor_velocity_rad_s) + " rad/s";
    } else if (j.identified && !(j.value > 0.0)) {
      j.identified = false;
      j.reason = "estimate " + num(j.value) + " is not positive";
    }
    r.motor_inertia_kgm2.push_back(j);
    r.motor_coulomb_friction_Nm.push_back(judge(sol.x(col_Fc(i)), sol.std(col_Fc(i)), mr, true));
    r.motor_viscous_friction_Nms_per_rad.push_back(judge(sol.x(col_Fv(i)), sol.std(col_Fv(i)), mr, true));
    if (opt.link_friction) {
      r.link_coulomb_friction_Nm.push_back(judge(sol.x(col_Fcl(i)), sol.std(col_Fcl(i)), mr, true));
      r.link_viscous_friction_Nms_per_rad.push_back(judge(sol.x(col_Fvl(i)), sol.std(col_Fvl(i)), mr, true));
    }
  }
  r.base = lr.base;
  r.base_covariance = sol.cov.topLeftCorner(nb, nb);
  for (int j = 0; j < nb; ++j) {
    const int p = r.base.independent[static_cast<std::size_t>(j)];
    r.base_names.push_back(robot.link_names[static_cast<std::size_t>(p / spatial::kBodyParams)] + "." +
                           kParamNames[p % spatial::kBodyParams]);
    r.base_parameters.push_back(judge(sol.x(j), sol.std(j), mr, false));
  }
  return r;
}

Eigen::MatrixXd base_torque_Nm(const ChainDescription& robot, const IdentifyResult& r, double g,
                               const Eigen::MatrixXd& q, const Eigen::MatrixXd& dq, const Eigen::MatrixXd& ddq) {
  Eigen::VectorXd pi(r.base.count());
  for (int j = 0; j < r.base.count(); ++j) pi(j) = r.base_parameters[static_cast<std::size_t>(j)].value;
  return with_chain(robot, [&](const auto& c0) {
    constexpr int N = std::decay_t<decltype(c0)>::kDof;
    const auto c = with_gravity(c0, g);
    Eigen::MatrixXd out(q.rows(), N);
    for (Eigen::Index k = 0; k < q.rows(); ++k) {
      const Vec<double, N> qk = q.row(k).transpose(), vk = dq.row(k).transpose(), ak = ddq.row(k).transpose();
      const Eigen::MatrixXd y = c.regressor(qk, vk, vk, ak);
      out.row(k) = (r.base.base_regressor(y) * pi).transpose();
    }
    return out;
  });
}

Eigen::MatrixXd rigid_body_torque_Nm(const ChainDescription& robot, double g, const Eigen::MatrixXd& q,
                                     const Eigen::MatrixXd& dq, const Eigen::MatrixXd& ddq) {
  return with_chain(robot, [&](const auto& c0) {
    constexpr int N = std::decay_t<decltype(c0)>::kDof;
    const auto c = with_gravity(c0, g);
    Eigen::MatrixXd out(q.rows(), N);
    for (Eigen::Index k = 0; k < q.rows(); ++k) {
      const Vec<double, N> qk = q.row(k).transpose(), vk = dq.row(k).transpose(), ak = ddq.row(k).transpose();
      out.row(k) = c.template dynamics<double>(qk, vk, vk, ak, true).transpose();
    }
    return out;
  });
}

}  // namespace fj::sim::identify
