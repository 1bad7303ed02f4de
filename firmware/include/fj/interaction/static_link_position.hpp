#pragma once
// The static link position q_bar(theta) of an elastic arm (Albu-Schaeffer, Ott & Hirzinger,
// IJRR 2007): the link angles at rest for motor angles theta, K (theta - q_bar) = g(q_bar).
// Found by the fixed-point iteration q <- theta - K^-1 g(q), which contracts where
// |K^-1 dg/dq| < 1 (the springs dominate the gravity gradient; shipped arms: K / |dg/dq| > 10).
// Its error shrinks by that factor per iteration; kStaticIterations of them from q = theta
// leave (|K^-1 dg/dq|)^4 of the deflection: below 1e-4 of it at the ratio 0.1.
// No heap, bounded time (kStaticIterations gravity evaluations).
#include "fj/model/flexible_joint_model.hpp"

namespace fj {

inline constexpr int kStaticIterations = 4;

template <FlexibleJointModel Model>
Vec<typename Model::Scalar, Model::kDof> static_link_position(const Model& model,
                                                              const Vec<typename Model::Scalar, Model::kDof>& theta_rad,
                                                              int iterations = kStaticIterations) {
  Vec<typename Model::Scalar, Model::kDof> q = theta_rad;
  for (int i = 0; i < iterations; ++i)
    q = theta_rad - model.gravity(q).cwiseQuotient(model.stiffness_Nm_per_rad);
  return q;
}

// The motor-side gravity compensation of the 2007 paper: g(q_bar(theta)), the spring torque that
// holds the arm at rest at motor angles theta.
template <FlexibleJointModel Model>
Vec<typename Model::Scalar, Model::kDof> motor_side_gravity_Nm(const Model& model,
                                                               const Vec<typename Model::Scalar, Model::kDof>& theta_rad) {
  return model.gravity(static_link_position(model, theta_rad));
}

}  // namespace fj
