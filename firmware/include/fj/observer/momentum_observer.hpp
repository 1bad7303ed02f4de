#pragma once
// Generalized-momentum observer for collision detection on an elastic arm (De Luca,
// Albu-Schaeffer, Haddadin & Hirzinger, IROS 2006), on the link side:
//   r(t) = K_O (p(t) - p(0) - integral_0^t (tau_J + C^T(q, q') q' - g(q) + r) ds),  p = M(q) q'
// with the spring torque tau_J = K (theta - q) from the motor and link encoders, so motor
// friction does not enter. For M q'' + C q' + g = tau_J + tau_ext (docs/interaction.md) and
// M' = C + C^T (the models' Christoffel C), r' = K_O (tau_ext - r): each r_i is tau_ext_i through
// a first-order lag of gain K_O,i [1/s]. No acceleration and no inverse of M are needed.
//
// Discrete form, one update per control period T with the sample (q_k, q'_k, theta_k):
//   I_k = I_{k-1} + T (beta_k + beta_{k-1}) / 2 + T r_{k-1},  beta = tau_J + C^T q' - g
//   r_k = K_O (p_k - p_0 - I_k)
// i.e. r_k = (1 - K_O T) r_{k-1} + K_O T tau_ext for a constant tau_ext (stable for
// K_O T < 2; valid() requires K_O T <= 1, no overshoot of the lag).
//
// Levels per joint, from |r_i|: contact above contact_threshold_Nm, collision above
// collision_threshold_Nm (Franka's pair of thresholds). Allocation-free, no exceptions, bounded
// time (one M, one C and one g per update); T is the controller's scalar (float on the M4F).
#include <cstdint>

#include "fj/control/measurement.hpp"
#include "fj/math/checks.hpp"
#include "fj/model/flexible_joint_model.hpp"

namespace fj {

enum class ContactLevel : std::uint8_t { kNone = 0, kContact = 1, kCollision = 2 };

template <class T, int N>
struct MomentumObserverOptions {
  Vec<T, N> gain_per_s = Vec<T, N>::Constant(T(50));  // K_O: the lag's bandwidth [rad/s]
  // 0 < contact <= collision, per joint [N m].
  Vec<T, N> contact_threshold_Nm = Vec<T, N>::Constant(T(2));
  Vec<T, N> collision_threshold_Nm = Vec<T, N>::Constant(T(4));
  T period_s = T(1e-3);

  // Finite, K_O > 0 with K_O T <= 1, T > 0, 0 < contact <= collision.
  bool valid() const {
    if (!all_finite(gain_per_s) || !all_finite(contact_threshold_Nm) ||
        !all_finite(collision_threshold_Nm) || !(period_s > T(0)))
      return false;
    for (int i = 0; i < N; ++i) {
      if (!(gain_per_s(i) > T(0)) || !(gain_per_s(i) * period_s <= T(1))) return false;
      if (!(contact_threshold_Nm(i) > T(0)) || !(contact_threshold_Nm(i) <= collision_threshold_Nm(i)))
        return false;
    }
    return true;
  }
};

template <FlexibleJointModel Model>
class MomentumObserver {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::kDof;
  using Vector = Vec<T, N>;
  using Options = MomentumObserverOptions<T, N>;

  // Invalid options: the observer never flags (valid() false, update() returns false).
  MomentumObserver(const Model& model, const Options& options)
      : model_(model), opt_(options), valid_(options.valid()) {}

  bool valid() const { return valid_; }
  const Options& options() const { return opt_; }

  // Starts the integral at the sample y (r = 0 there): the arm is assumed free at that moment.
  void reset(const JointMeasurement<T, N>& y) {
    started_ = false;
    update(y);
  }

  // One period's sample. False (state untouched) for an invalid observer or a non-finite
  // sample; the levels then stay as they were.
  bool update(const JointMeasurement<T, N>& y) {
    if (!valid_ || !y.finite()) return false;
    const Vector p = model_.inertia(y.ql_rad) * y.dql_rad_s;
    const Vector tau_J = model_.stiffness_Nm_per_rad.cwiseProduct(y.qm_rad - y.ql_rad);
    const Vector beta = tau_J + model_.coriolis(y.ql_rad, y.dql_rad_s).transpose() * y.dql_rad_s -
                        model_.gravity(y.ql_rad);
    if (!started_) {
      p0_ = p;
      integral_.setZero();
      r_.setZero();
      latched_joint_ = -1;
      started_ = true;
    } else {
      integral_ += opt_.period_s * (T(0.5) * (beta + beta_prev_) + r_);
      r_ = opt_.gain_per_s.cwiseProduct(p - p0_ - integral_);
    }
    beta_prev_ = beta;
    classify();
    return true;
  }

  // The residual r [N m]: the estimate of tau_ext.
  const Vector& residual() const { return r_; }
  ContactLevel level(int joint) const { return levels_[joint]; }
  // Some joint at the collision level now / at least the contact level now.
  bool detected() const { return collision_; }
  bool contact() const { return contact_; }
  // The joint with the largest |r_i| / collision_threshold_i among those at contact level or
  // above now; -1: none.
  int joint() const { return joint_; }
  // The first joint that reached the collision level since reset(); -1: none yet.
  int latched_joint() const { return latched_joint_; }

 private:
  void classify() {
    collision_ = contact_ = false;
    joint_ = -1;
    T worst(0);
    for (int i = 0; i < N; ++i) {
      const T a = r_(i) < T(0) ? -r_(i) : r_(i);
      levels_[i] = a > opt_.collision_threshold_Nm(i) ? ContactLevel::kCollision
                   : a > opt_.contact_threshold_Nm(i) ? ContactLevel::kContact
                                                      : ContactLevel::kNone;
      if (levels_[i] == ContactLevel::kNone) continue;
      contact_ = true;
      const T ratio = a / opt_.collision_threshold_Nm(i);
      if (joint_ < 0 || ratio > worst) {
        worst = ratio;
        joint_ = i;
      }
    }
    for (int i = 0; i < N; ++i) collision_ = collision_ || levels_[i] == ContactLevel::kCollision;
    if (collision_ && latched_joint_ < 0) {
      // The most loaded joint at the collision level.
      T most(0);
      for (int i = 0; i < N; ++i) {
        if (levels_[i] != ContactLevel::kCollision) continue;
        const T ratio = (r_(i) < T(0) ? -r_(i) : r_(i)) / opt_.collision_threshold_Nm(i);
        if (latched_joint_ < 0 || ratio > most) {
          most = ratio;
          latched_joint_ = i;
        }
      }
    }
  }

  Model model_;
  Options opt_;
  bool valid_ = false;
  bool started_ = false;
  Vector p0_ = Vector::Zero();
  Vector integral_ = Vector::Zero();
  Vector beta_prev_ = Vector::Zero();
  Vector r_ = Vector::Zero();
  ContactLevel levels_[N] = {};
  bool collision_ = false;
  bool contact_ = false;
  int joint_ = -1;
  int latched_joint_ = -1;
};

}  // namespace fj
