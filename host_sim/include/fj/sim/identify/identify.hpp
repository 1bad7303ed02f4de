#pragma once
// Identification of an elastic-joint arm from a position log (host only).
//
// Model, per joint i, with d = q_m - q_l the spring's deflection:
//   link:  Y(q_l, q_l', q_l'') pi  [+ F_cl,i s(q_l,i') + F_vl,i q_l,i']  = K_i d_i
//   motor: J_i q_m,i'' + K_i d_i + F_c,i s(q_m,i') + F_v,i q_m,i'         = tau_i
// pi the link base parameters (Gautier; fj/sim/robots/base_parameters.hpp), s(v) = tanh(v / v_e)
// the plant's regularised sign (fj/model/joint_friction.hpp).
//
// Formulation: both equations are linear in x = (pi, K, J, F_c, F_v [, F_cl, F_vl]), K entering
// both, so they are stacked into one regression A x = b (the link rows have b = 0, the motor
// rows b = tau). Stacking, rather than solving the motor equation for K and then the link
// equation for pi given K, keeps the information the link rows carry about K (the spring torque
// is what moves the links) and gives one covariance for every parameter, so the standard
// deviation of pi includes the uncertainty of K. Weighted least squares (Gautier's two steps):
// an ordinary solve, then each block of rows (link i, motor i) weighted by the inverse of its
// residual variance; cov(x) = sigma^2 (A_w^T A_w)^-1 with sigma^2 = |r_w|^2 / (rows - params).
//
// Signals: q_l, q_m and tau are filtered by the same zero-phase low-pass (identify/filter.hpp)
// so the linear motor equation holds exactly between the filtered signals; the derivatives are
// central differences of the filtered positions; the filter's edge samples are dropped, and the
// rows are decimated to five samples per period of the cut-off (neighbouring samples of a
// low-passed signal carry no independent noise, which the covariance assumes). Motor rows of a
// joint whose motor moves slower than min_motor_velocity_rad_s are left out (near zero
// velocity friction sticks and the regularised sign is not the friction).
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "fj/sim/identify/log.hpp"
#include "fj/sim/robots/base_parameters.hpp"
#include "fj/sim/robots/chain_description.hpp"

namespace fj::sim::identify {

struct IdentifyOptions {
  double cutoff_hz = 10.0;              // zero-phase low-pass cut-off (each pass -3 dB)
  double torque_delay_s = 0.0;          // tau acts this long after it was commanded
  // The logged torque is held from its sample to the next (a zero-order hold, as drives and
  // fj-sim apply it): on average it acts half a sample late, added to torque_delay_s. Measured on
  // three_joint-move's unquantised trace: without it a spurious motor Coulomb friction of 0.002
  // to 0.012 N m (20 to 90 std) and J of joint 2 0.09 % high; with it none, and K and J within
  // 1e-6 relative.
  bool torque_zero_order_hold = true;
  double gravity_m_s2 = 9.81;           // along -z of the URDF's base frame
  double smoothing_velocity_rad_s = 1e-3;  // v_e of s(v), the plant's default
  double min_motor_velocity_rad_s = 0.05;
  double max_relative_std = 0.05;       // above: not identified
  double min_deflection_counts = 20.0;  // rms spring deflection below: K not identified
  double link_counts_per_rev = 131072;  // the link encoder (2^17), converts the deflection to counts
  bool link_friction = false;           // estimate link-side Coulomb and viscous friction too
};

// One estimated number. When !identified, `reason` says why and the value must not be used.
struct Estimate {
  double value = 0.0;
  double std = 0.0;
  bool identified = false;
  std::string reason;
};

struct IdentifyResult {
  int joints = 0;
  std::vector<Estimate> stiffness_Nm_per_rad, motor_inertia_kgm2, motor_coulomb_friction_Nm,
      motor_viscous_friction_Nms_per_rad, link_coulomb_friction_Nm, link_viscous_friction_Nms_per_rad;
  BaseParameters base;
  std::vector<std::string> base_names;           // "link.m", "link.mcx", ... of the independent column
  std::vector<Estimate> base_parameters;
  Eigen::MatrixXd base_covariance;
  double condition_number = 0.0;                 // of A_w with unit-norm columns
  Eigen::VectorXd link_residual_rms_Nm, motor_residual_rms_Nm, deflection_rms_counts, tau_rms_Nm;
  Eigen::Index rows_used = 0;                    // samples after edges and decimation
  Eigen::Index edge_samples = 0;
  int decimation = 1;
  double sample_period_s = 0.0;
};

// Throws LogError when the log cannot be used (too short once the edges are dropped, no joint
// moving, a cut-off at or above 0.4 of the sample rate, a negative delay, joint count other
// than the robot's).
IdentifyResult identify(const ChainDescription& robot, const JointLog& log, const IdentifyOptions& options = {});

// Y_base(q, q', q'') pi_base per sample (rows) and joint (columns): the identified rigid-body
// torque, gravity as in `options`.
Eigen::MatrixXd base_torque_Nm(const ChainDescription& robot, const IdentifyResult& r, double gravity_m_s2,
                               const Eigen::MatrixXd& q, const Eigen::MatrixXd& dq, const Eigen::MatrixXd& ddq);

// M q'' + C q' + g of the robot's own inertials (truth when the URDF is the true arm).
Eigen::MatrixXd rigid_body_torque_Nm(const ChainDescription& robot, double gravity_m_s2, const Eigen::MatrixXd& q,
                                     const Eigen::MatrixXd& dq, const Eigen::MatrixXd& ddq);

}  // namespace fj::sim::identify
