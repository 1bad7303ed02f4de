#pragma once
// The stacked identification regressor of an elastic-joint arm and its condition number, as
// fj-excite optimises it (docs/identification.md) and an identification can reuse it.
// The two equations of the Spong model are linear in the unknowns:
//   link:  Y_base(q, q', q'') theta_base = K (qm - q)                  (base_parameters.hpp)
//   motor: J qm'' + K (qm - q) + Fc sign(qm') + Fv qm' = tau            (per joint)
// so the link rows are Y_base stacked over samples and each joint's motor rows are
// [qm - q, qm'', sign(qm'), qm'] (columns K, J, Fc, Fv). Host only (dynamic Eigen).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "fj/model/serial_chain.hpp"
#include "fj/sim/robots/base_parameters.hpp"

namespace fj::sim {

// Y_base at each sample, rows s N + i (sample s, joint i): q, dq, ddq hold one state per sample.
template <int N>
Eigen::MatrixXd stacked_base_regressor(const SerialChain<double, N>& chain, const BaseParameters& base,
                                       const std::vector<Vec<double, N>>& q, const std::vector<Vec<double, N>>& dq,
                                       const std::vector<Vec<double, N>>& ddq) {
  const auto S = static_cast<Eigen::Index>(q.size());
  Eigen::MatrixXd W(S * N, base.count());
  for (Eigen::Index s = 0; s < S; ++s) {
    const auto k = static_cast<std::size_t>(s);
    const Mat<double, N, SerialChain<double, N>::kParams> Y = chain.regressor(q[k], dq[k], dq[k], ddq[k]);
    for (int c = 0; c < base.count(); ++c) W.block(s * N, c, N, 1) = Y.col(base.independent[static_cast<std::size_t>(c)]);
  }
  return W;
}

// One joint's motor-equation regressor over samples: columns [qm - q, qm'', sign(qm'), qm'],
// the coefficients of K, J, Fc and Fv.
inline Eigen::MatrixXd motor_regressor(const Eigen::VectorXd& deflection_rad, const Eigen::VectorXd& ddqm_rad_s2,
                                       const Eigen::VectorXd& dqm_rad_s) {
  Eigen::MatrixXd W(deflection_rad.size(), 4);
  W.col(0) = deflection_rad;
  W.col(1) = ddqm_rad_s2;
  for (Eigen::Index s = 0; s < dqm_rad_s.size(); ++s)
    W(s, 2) = dqm_rad_s(s) > 0.0 ? 1.0 : dqm_rad_s(s) < 0.0 ? -1.0 : 0.0;
  W.col(3) = dqm_rad_s;
  return W;
}

// The condition number of the block-diagonal matrix diag(blocks) with every column scaled to
// unit 2-norm (so it does not depend on the parameters' units): sqrt(largest / smallest
// eigenvalue of the scaled Gram matrices over all blocks). Infinity when a column is zero or a
// block is rank-deficient (to double precision of the Gram matrix, cond > 1e7).
inline double block_condition_number(const std::vector<Eigen::MatrixXd>& blocks) {
  double lmax = 0.0, lmin = std::numeric_limits<double>::infinity();
  for (const Eigen::MatrixXd& A : blocks) {
    Eigen::MatrixXd G = A.transpose() * A;
    const Eigen::VectorXd d = G.diagonal();
    if (!(d.minCoeff() > 0.0) || !G.allFinite()) return std::numeric_limits<double>::infinity();
    const Eigen::VectorXd inv = d.cwiseSqrt().cwiseInverse();
    G = inv.asDiagonal() * G * inv.asDiagonal();
    const Eigen::VectorXd l = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(G, Eigen::EigenvaluesOnly).eigenvalues();
    lmax = std::max(lmax, l(l.size() - 1));
    lmin = std::min(lmin, l(0));
  }
  if (!(lmin > 1e-14 * lmax)) return std::numeric_limits<double>::infinity();
  return std::sqrt(lmax / lmin);
}

}  // namespace fj::sim
