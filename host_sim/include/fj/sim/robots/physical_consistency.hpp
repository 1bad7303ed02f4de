#pragma once
// Physical consistency of a rigid body's inertial parameters: could some mass distribution
// (density >= 0) have them? For mass m, centre of mass c and rotational inertia I_c about c:
//   1. m finite and m >= 0 (a link that a joint moves needs m > 0: the loader checks that on the
//      merged body); a body of mass 0 has no rotational inertia (I_c = 0);
//   2. I_c symmetric positive semidefinite: every principal moment (eigenvalue) >= 0. A URDF's
//      six numbers (ixx .. izz) are symmetric by construction;
//   3. the principal moments satisfy the triangle inequality, l1 + l2 >= l3 for every ordering.
// 3 implies 2 (l1 >= |l2 - l3| >= 0); 2 is reported first because it is the plainer message.
// Together they are equivalent to the 4x4 pseudo-inertia
//   P = [ 1/2 tr(I_c) 1 - I_c + m c c^T , m c ; m c^T , m ]
// being positive semidefinite (Wensing, Kim & Slotine, RA-L 2017; the triangle inequality:
// Traversaro et al. 2016): P is positive semidefinite iff its Schur complement
// 1/2 tr(I_c) 1 - I_c is, whose eigenvalues are 1/2(l_j + l_k - l_i).
//
// Tolerance (CAD round-off): a moment may fall short by kInertiaRelativeTolerance times the sum
// of the principal moments (the trace), plus kInertiaAbsoluteTolerance_kgm2. A CAD export prints
// about 6 significant digits; a thin rod (l1 = 0, l2 = l3) printed so misses the triangle
// inequality by up to about 1.5e-5 of its trace, which the 1e-4 admits; an inertia that is wrong
// by more than 0.01 % of its trace is refused.
// Host only (Eigen, std::string).
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "fj/model/spatial.hpp"

namespace fj::sim {

inline constexpr double kInertiaRelativeTolerance = 1e-4;
inline constexpr double kInertiaAbsoluteTolerance_kgm2 = 1e-12;

namespace consistency_detail {
inline std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
}  // namespace consistency_detail

// The first violated condition for mass m and inertia I about the centre of mass, as a sentence
// naming the condition and the numbers; nullopt when consistent (within the tolerance above).
inline std::optional<std::string> inertial_violation(double mass_kg, const Eigen::Matrix3d& inertia_com_kgm2) {
  using consistency_detail::num;
  if (!std::isfinite(mass_kg) || !inertia_com_kgm2.allFinite()) return "mass or inertia is not finite";
  if (mass_kg < 0.0) return "mass " + num(mass_kg) + " kg is negative (needs mass >= 0)";
  const Eigen::Matrix3d& I = inertia_com_kgm2;
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > kInertiaRelativeTolerance * I.cwiseAbs().maxCoeff())
    return "inertia tensor is not symmetric";
  const Eigen::Vector3d l = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (I + I.transpose()), Eigen::EigenvaluesOnly)
                                .eigenvalues();  // ascending
  const double tol = kInertiaRelativeTolerance * l.cwiseAbs().sum() + kInertiaAbsoluteTolerance_kgm2;
  if (mass_kg == 0.0 && l.cwiseAbs().maxCoeff() > tol)
    return "mass is 0 but the inertia is not (largest principal moment " + num(l(2)) + " kg m^2)";
  if (l(0) < -tol)
    return "inertia tensor is not positive semidefinite (principal moment " + num(l(0)) +
           " kg m^2 is negative; needs every principal moment >= 0)";
  if (l(0) + l(1) < l(2) - tol)
    return "principal moments violate the triangle inequality: " + num(l(0)) + " + " + num(l(1)) + " < " + num(l(2)) +
           " kg m^2 (needs the two smaller to sum to at least the largest)";
  return std::nullopt;
}

// The same for a body's ten parameters in the fj/model/spatial.hpp layout (m, m c, inertia about
// the body origin: xx xy xz yy yz zz), as fj::SerialChain::link_params(i) holds them. Use it on an
// identified or edited model: for m > 0 it checks exactly the pseudo-inertia condition above.
inline std::optional<std::string> body_params_violation(const Vec<double, spatial::kBodyParams>& p) {
  const double m = p(0);
  if (!p.allFinite()) return "parameters are not finite";
  Eigen::Matrix3d I_o;
  I_o << p(4), p(5), p(6), p(5), p(7), p(8), p(6), p(8), p(9);
  const Eigen::Vector3d h = p.segment<3>(1);
  if (m == 0.0) {
    if (h.norm() > 0.0) return "mass is 0 but the first moment m c is not";
    return inertial_violation(0.0, I_o);
  }
  if (m < 0.0) return inertial_violation(m, I_o);
  const Eigen::Vector3d c = h / m;
  const Eigen::Matrix3d I_c = I_o - m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  return inertial_violation(m, I_c);
}

// The 4x4 pseudo-inertia of a body's ten parameters (P above, with the inertia about the body
// origin: P = [1/2 tr(I_o) 1 - I_o, h; h^T, m]); its smallest eigenvalue is a margin an
// identification can constrain to be >= 0.
inline Eigen::Matrix4d pseudo_inertia(const Vec<double, spatial::kBodyParams>& p) {
  Eigen::Matrix3d I_o;
  I_o << p(4), p(5), p(6), p(5), p(7), p(8), p(6), p(8), p(9);
  Eigen::Matrix4d P;
  P.topLeftCorner<3, 3>() = 0.5 * I_o.trace() * Eigen::Matrix3d::Identity() - I_o;
  P.topRightCorner<3, 1>() = p.segment<3>(1);
  P.bottomLeftCorner<1, 3>() = p.segment<3>(1).transpose();
  P(3, 3) = p(0);
  return P;
}

// Every link of a model whose parameters are not consistent: "link 'NAME': <violation>", one per
// offending link, in chain order; empty when all are. `names` labels the links (may be shorter).
template <class Theta>
std::vector<std::string> chain_violations(const Theta& theta, const std::vector<std::string>& names) {
  std::vector<std::string> out;
  const int links = static_cast<int>(theta.size()) / spatial::kBodyParams;
  for (int i = 0; i < links; ++i) {
    const Vec<double, spatial::kBodyParams> p = theta.template segment<spatial::kBodyParams>(spatial::kBodyParams * i);
    if (auto v = body_params_violation(p)) {
      const std::string name =
          i < static_cast<int>(names.size()) ? names[static_cast<std::size_t>(i)] : "#" + std::to_string(i + 1);
      out.push_back("link '" + name + "': " + *v);
    }
  }
  return out;
}

}  // namespace fj::sim
