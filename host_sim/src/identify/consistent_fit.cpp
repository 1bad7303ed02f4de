#include "fj/sim/identify/consistent_fit.hpp"

#include <cmath>
#include <stdexcept>

#include <ceres/ceres.h>

#include "fj/sim/robots/physical_consistency.hpp"

namespace fj::sim::identify {
namespace {

constexpr int kP = spatial::kBodyParams;
// The last continuation step's iteration limit. Measured on the identification proof's paper-arm
// log: with 200 it stopped at the limit 1.5e-4 std from the estimate; it converges in 1472
// (1.8e-8 std, 0.07 s for the whole fit).
constexpr int kFinalIterations = 3000;
// A link whose pseudo-inertia's smallest eigenvalue ends below this fraction of its trace is at
// the boundary of the consistent set (d_i < -9 or so; the proof's fits end at 1e-9 to 1e-17).
constexpr double kBoundaryEigenvalueOverTrace = 1e-8;

// xi = (a, d1, d2, d3, s12, s23, s13, t1, t2, t3) -> (m, h, I about the link origin).
template <class T>
void theta_of(const T* xi, T* theta) {
  using std::exp;
  const T e = exp(xi[0]);
  T U[4][4] = {};
  U[0][0] = e * exp(xi[1]);
  U[1][1] = e * exp(xi[2]);
  U[2][2] = e * exp(xi[3]);
  U[0][1] = e * xi[4];
  U[1][2] = e * xi[5];
  U[0][2] = e * xi[6];
  U[0][3] = e * xi[7];
  U[1][3] = e * xi[8];
  U[2][3] = e * xi[9];
  U[3][3] = e;
  T P[4][4];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      T s = T(0);
      for (int k = 0; k < 4; ++k) s += U[r][k] * U[c][k];
      P[r][c] = s;
    }
  // P = [Sigma h; h^T m], Sigma = int x x^T dm, I = tr(Sigma) 1 - Sigma.
  const T tr = P[0][0] + P[1][1] + P[2][2];
  theta[0] = P[3][3];
  theta[1] = P[0][3];
  theta[2] = P[1][3];
  theta[3] = P[2][3];
  theta[4] = tr - P[0][0];
  theta[5] = -P[0][1];
  theta[6] = -P[0][2];
  theta[7] = tr - P[1][1];
  theta[8] = -P[1][2];
  theta[9] = tr - P[2][2];
}

// Log-Cholesky coordinates of a positive-definite pseudo-inertia: P = U U^T with U upper
// triangular, from the Cholesky factor of the reversed matrix.
std::array<double, kP> log_cholesky_of(const Eigen::Matrix4d& P) {
  Eigen::Matrix4d R = P.colwise().reverse().rowwise().reverse();  // reversal E P E
  const Eigen::LLT<Eigen::Matrix4d> llt(R);
  if (llt.info() != Eigen::Success) throw std::runtime_error("pseudo-inertia not positive definite");
  const Eigen::Matrix4d L = llt.matrixL();
  const Eigen::Matrix4d U = L.colwise().reverse().rowwise().reverse();  // E L E, upper
  const double e = U(3, 3);
  std::array<double, kP> xi{};
  xi[0] = std::log(e);
  xi[1] = std::log(U(0, 0) / e);
  xi[2] = std::log(U(1, 1) / e);
  xi[3] = std::log(U(2, 2) / e);
  xi[4] = U(0, 1) / e;
  xi[5] = U(1, 2) / e;
  xi[6] = U(0, 2) / e;
  xi[7] = U(0, 3) / e;
  xi[8] = U(1, 3) / e;
  xi[9] = U(2, 3) / e;
  return xi;
}

struct BaseResidual {
  Eigen::MatrixXd B;  // r x 10 N: base parameters of theta, rows already divided by std
  Eigen::VectorXd target;
  int links;
  const double* gain;  // the continuation's weight on these residuals
  template <class T>
  bool operator()(T const* const* xi, T* res) const {
    std::vector<T> theta(static_cast<std::size_t>(kP * links));
    for (int i = 0; i < links; ++i) theta_of(xi[i], theta.data() + kP * i);
    for (Eigen::Index j = 0; j < B.rows(); ++j) {
      T s = T(-target(j));
      for (Eigen::Index c = 0; c < B.cols(); ++c)
        if (B(j, c) != 0.0) s += B(j, c) * theta[static_cast<std::size_t>(c)];
      res[j] = *gain * s;
    }
    return true;
  }
};

struct PriorResidual {
  Vec<double, kP> theta0, inv_scale;
  template <class T>
  bool operator()(const T* xi, T* res) const {
    T theta[kP];
    theta_of(xi, theta);
    for (int c = 0; c < kP; ++c) res[c] = (theta[c] - T(theta0(c))) * T(inv_scale(c));
    return true;
  }
};

}  // namespace

Vec<double, kP> params_from_log_cholesky(const double* xi) {
  Vec<double, kP> p;
  theta_of(xi, p.data());
  return p;
}

ConsistentFit fit_consistent_inertials(const ChainDescription& prior, const IdentifyResult& est, double prior_weight) {
  const int N = prior.dof();
  const int nb = est.base.count();
  // B theta = theta_1 + beta theta_2, each row divided by the estimate's std.
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nb, kP * N);
  Eigen::VectorXd target(nb);
  for (int j = 0; j < nb; ++j) {
    const Estimate& e = est.base_parameters[static_cast<std::size_t>(j)];
    // A base parameter the data leave undetermined gets no weight; a noise-free estimate's std
    // is floored at 1e-9 of its value so the weight stays finite.
    const double sd = std::max(e.std, 1e-9 * std::abs(e.value) + 1e-15);
    const double w = std::isfinite(e.std) ? 1.0 / sd : 0.0;
    B(j, est.base.independent[static_cast<std::size_t>(j)]) = w;
    for (std::size_t l = 0; l < est.base.dependent.size(); ++l)
      B(j, est.base.dependent[l]) = w * est.base.beta(j, static_cast<Eigen::Index>(l));
    target(j) = w * e.value;
  }

  // The start: the parameters nearest the prior (in the prior's scales) whose base parameters
  // are the estimate exactly, theta0 + S (B S)^+ (pi - B theta0), link by link where that link's
  // pseudo-inertia is positive definite, else the prior's. Started from the prior alone, Ceres
  // stopped after 500 iterations 28 std away on a quantised 3-joint log.
  Eigen::VectorXd theta0(kP * N), scale(kP * N);
  Eigen::MatrixXd Bu = Eigen::MatrixXd::Zero(nb, kP * N);
  Eigen::VectorXd pi(nb);
  for (int j = 0; j < nb; ++j) {
    Bu(j, est.base.independent[static_cast<std::size_t>(j)]) = 1.0;
    for (std::size_t l = 0; l < est.base.dependent.size(); ++l)
      Bu(j, est.base.dependent[l]) = est.base.beta(j, static_cast<Eigen::Index>(l));
    pi(j) = est.base_parameters[static_cast<std::size_t>(j)].value;
  }
  for (int i = 0; i < N; ++i) {
    const Vec<double, kP> p0 = prior.link_params[static_cast<std::size_t>(i)];
    theta0.segment<kP>(kP * i) = p0;
    const double rho2 = std::max((p0(4) + p0(7) + p0(9)) / (2.0 * std::max(p0(0), 1e-12)), 1e-6);
    scale(kP * i) = p0(0);
    scale.segment<3>(kP * i + 1).setConstant(p0(0) * std::sqrt(rho2));
    scale.segment<6>(kP * i + 4).setConstant(p0(0) * rho2);
  }
  const Eigen::MatrixXd BS = Bu * scale.asDiagonal();
  const Eigen::VectorXd z = BS.completeOrthogonalDecomposition().solve(pi - Bu * theta0);
  const Eigen::VectorXd theta_start = theta0 + scale.cwiseProduct(z);

  std::vector<std::array<double, kP>> xi(static_cast<std::size_t>(N));
  double gain = 1.0;
  ceres::Problem problem;
  auto* base_cost = new ceres::DynamicAutoDiffCostFunction<BaseResidual, 4>(new BaseResidual{B, target, N, &gain});
  std::vector<double*> blocks;
  for (int i = 0; i < N; ++i) {
    const Vec<double, kP> p0 = prior.link_params[static_cast<std::size_t>(i)];
    if (!(p0(0) > 0.0))
      throw std::runtime_error("link '" + prior.link_names[static_cast<std::size_t>(i)] + "': prior mass not positive");
    Eigen::Matrix4d P = fj::sim::pseudo_inertia(p0);
    // A prior on the boundary (a rod, a point mass) is moved inside by a small isotropic spread.
    for (double eps = 1e-9 * P.trace(); Eigen::LLT<Eigen::Matrix4d>(P).info() != Eigen::Success; eps *= 10.0) {
      if (eps > P.trace())
        throw std::runtime_error("link '" + prior.link_names[static_cast<std::size_t>(i)] +
                                 "': prior pseudo-inertia cannot be made positive definite");
      P += eps * Eigen::Matrix4d::Identity();
    }
    xi[static_cast<std::size_t>(i)] = log_cholesky_of(P);
    const Eigen::Matrix4d Ps = fj::sim::pseudo_inertia(theta_start.segment<kP>(kP * i));
    if (Eigen::LLT<Eigen::Matrix4d>(Ps).info() == Eigen::Success && Ps.eigenvalues().real().minCoeff() > 0.0)
      xi[static_cast<std::size_t>(i)] = log_cholesky_of(Ps);
    blocks.push_back(xi[static_cast<std::size_t>(i)].data());
    base_cost->AddParameterBlock(kP);
    const double tr = p0(4) + p0(7) + p0(9);
    const double rho2 = std::max(tr / (2.0 * p0(0)), 1e-6);
    Vec<double, kP> inv_scale;
    inv_scale(0) = 1.0 / p0(0);
    inv_scale.segment<3>(1).setConstant(1.0 / (p0(0) * std::sqrt(rho2)));
    inv_scale.segment<6>(4).setConstant(1.0 / (p0(0) * rho2));
    inv_scale *= std::sqrt(prior_weight);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorResidual, kP, kP>(new PriorResidual{p0, inv_scale}),
                             nullptr, xi[static_cast<std::size_t>(i)].data());
  }
  base_cost->SetNumResiduals(nb);
  problem.AddResidualBlock(base_cost, nullptr, blocks);

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  // 200 per warm-start step; the last step, whose termination is reported, up to kFinalIterations.
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.num_threads = 1;
  // Continuation: the base residuals' weight raised from 1e-4 to 1 by decades, each solve
  // started where the last ended (a start whose pseudo-inertia had to come from the prior is
  // far, in std units, from the estimate, and the full weight made the problem too stiff for
  // 500 iterations).
  ConsistentFit fit;
  int iterations = 0;
  ceres::Solver::Summary summary;
  for (double g : {1e-4, 1e-3, 1e-2, 1e-1, 1.0}) {
    gain = g;
    if (g == 1.0) options.max_num_iterations = kFinalIterations;
    ceres::Solve(options, &problem, &summary);
    iterations += static_cast<int>(summary.iterations.size());
  }
  fit.converged = summary.termination_type == ceres::CONVERGENCE;
  fit.report = std::to_string(iterations) + " iterations over 5 continuation steps; last: " + summary.BriefReport();
  // Where the fit ends near a singular pseudo-inertia, the nearest consistent body is on the
  // boundary of the consistent set (a flat or degenerate body: the triangle inequality an
  // equality, or a moment 0), which the log-Cholesky coordinates reach only as a d_i goes to
  // -infinity. Measured on the identification proof's iiwa log: five of seven links end at 1e-9
  // to 1e-15 of their trace, the cost still falling after 3000 iterations of the last step (1.27
  // to 0.92; 0.87 with 2000 in every step), so Ceres stops at its iteration limit.
  for (int i = 0; i < N; ++i) {
    const Eigen::Matrix4d P = fj::sim::pseudo_inertia(params_from_log_cholesky(xi[static_cast<std::size_t>(i)].data()));
    const double ratio = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(P).eigenvalues()(0) / P.trace();
    fit.min_eigenvalue_over_trace.push_back(ratio);
    if (ratio < kBoundaryEigenvalueOverTrace) fit.boundary_links.push_back(prior.link_names[static_cast<std::size_t>(i)]);
  }
  if (fit.converged) {
    fit.status = "converged";
  } else if (!fit.boundary_links.empty()) {
    fit.status = "boundary";
    std::string names;
    for (const std::string& n : fit.boundary_links) names += (names.empty() ? "" : ", ") + n;
    fit.reason = "Ceres did not converge (" + std::string(ceres::TerminationTypeToString(summary.termination_type)) +
                 " after " + std::to_string(summary.iterations.size()) +
                 " iterations of the last step): the nearest consistent inertials are on the boundary of physical "
                 "consistency (a flat or degenerate body) on " + names +
                 ", which the log-Cholesky coordinates reach only in the limit";
  } else {
    fit.status = "not converged";
    fit.reason = "Ceres did not converge (" + std::string(ceres::TerminationTypeToString(summary.termination_type)) +
                 " after " + std::to_string(summary.iterations.size()) + " iterations of the last step)";
  }
  Eigen::VectorXd theta(kP * N);
  for (int i = 0; i < N; ++i) {
    fit.link_params.push_back(params_from_log_cholesky(xi[static_cast<std::size_t>(i)].data()));
    theta.segment<kP>(kP * i) = fit.link_params.back();
  }
  const Eigen::VectorXd pb = est.base.base_theta(theta);
  for (int j = 0; j < nb; ++j) {
    const Estimate& e = est.base_parameters[static_cast<std::size_t>(j)];
    if (std::isfinite(e.std) && e.std > 0.0)
      fit.max_base_error_std = std::max(fit.max_base_error_std, std::abs(pb(j) - e.value) / e.std);
  }
  return fit;
}

}  // namespace fj::sim::identify
