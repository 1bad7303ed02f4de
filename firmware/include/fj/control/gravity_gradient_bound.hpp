#pragma once
// alpha = sup_q |dG/dq| (the induced 2-norm), for the models of the core: the constant in
// Tomei's condition (motor_pd_gravity_controller.hpp). Both bounds use that dG/dq = Hessian of U
// is symmetric, so its 2-norm is at most its largest absolute row sum.
//   one link:  dG/dq = -a2 sin q                                  -> alpha = |a2|
//   two links: dG/dq = -[[a4 s1 + a5 s12, a5 s12], [a5 s12, a5 s12]] -> alpha = |a4| + 2 |a5|
#include <cmath>

#include "fj/model/one_link_arm.hpp"
#include "fj/model/two_link_planar_arm.hpp"

namespace fj {

template <class T>
T gravity_gradient_bound(const OneLinkArm<T>& m) {
  return std::fabs(m.theta(1));
}

template <class T>
T gravity_gradient_bound(const TwoLinkPlanarArm<T>& m) {
  return std::fabs(m.theta(3)) + T(2) * std::fabs(m.theta(4));
}

}  // namespace fj
