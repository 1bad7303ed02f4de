#pragma once
// Zero-phase low-pass filtering and differentiation of sampled positions (host only).
//
// The filter is a second-order Butterworth section (bilinear transform, cut-off pre-warped) run
// forward and then backward over the signal: zero phase, a fourth-order roll-off, and a gain
// of 1/2 (-6 dB) at the cut-off (each pass -3 dB). Both ends are padded by odd reflection over
// `pad` samples and each pass starts in the steady state of its first input, which keeps the
// start-up transient small; the caller still drops `edge_samples` at each end.
#include <Eigen/Dense>

namespace fj::sim::identify {

struct ZeroPhaseLowpass {
  double cutoff_hz;
  double sample_rate_hz;

  // Samples at each end whose value the padding and the start-up transient still touch: two
  // periods of the cut-off (the section's impulse response has decayed below 1e-3 of its peak
  // after 1.2 periods; the margin covers the reflection's mismatch in slope).
  Eigen::Index edge_samples() const;

  // Filters every column.
  Eigen::MatrixXd apply(const Eigen::MatrixXd& x) const;
};

// Central differences of every column at the sample spacing dt_s: first and second derivative
// (the first and last rows repeat their neighbour's value; callers drop them with the edges).
Eigen::MatrixXd first_derivative(const Eigen::MatrixXd& x, double dt_s);
Eigen::MatrixXd second_derivative(const Eigen::MatrixXd& x, double dt_s);

}  // namespace fj::sim::identify
