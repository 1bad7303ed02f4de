#include "fj/sim/identify/filter.hpp"

#include <algorithm>
#include <cmath>

namespace fj::sim::identify {
namespace {

struct Biquad {
  double b0, b1, b2, a1, a2;
};

Biquad butterworth2(double fc_hz, double fs_hz) {
  const double k = std::tan(M_PI * fc_hz / fs_hz);
  const double norm = 1.0 / (1.0 + M_SQRT2 * k + k * k);
  Biquad q{};
  q.b0 = k * k * norm;
  q.b1 = 2.0 * q.b0;
  q.b2 = q.b0;
  q.a1 = 2.0 * (k * k - 1.0) * norm;
  q.a2 = (1.0 - M_SQRT2 * k + k * k) * norm;
  return q;
}

// One pass (transposed direct form II) in place, started in the steady state of x[0].
void pass(const Biquad& q, Eigen::VectorXd& x) {
  const double c = x(0);
  double z2 = (q.b2 - q.a2) * c;
  double z1 = (1.0 - q.b0) * c;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const double in = x(k);
    const double out = q.b0 * in + z1;
    z1 = q.b1 * in - q.a1 * out + z2;
    z2 = q.b2 * in - q.a2 * out;
    x(k) = out;
  }
}

}  // namespace

Eigen::Index ZeroPhaseLowpass::edge_samples() const {
  return static_cast<Eigen::Index>(std::ceil(2.0 * sample_rate_hz / cutoff_hz));
}

Eigen::MatrixXd ZeroPhaseLowpass::apply(const Eigen::MatrixXd& x) const {
  const Biquad q = butterworth2(cutoff_hz, sample_rate_hz);
  const Eigen::Index n = x.rows();
  const Eigen::Index pad = std::min<Eigen::Index>(n - 1, 3 * edge_samples());
  Eigen::MatrixXd out(n, x.cols());
  Eigen::VectorXd buf(n + 2 * pad);
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    const auto col = x.col(c);
    for (Eigen::Index k = 0; k < pad; ++k) {
      buf(k) = 2.0 * col(0) - col(pad - k);                // odd reflection about the first sample
      buf(n + pad + k) = 2.0 * col(n - 1) - col(n - 2 - k);  // and the last
    }
    buf.segment(pad, n) = col;
    pass(q, buf);
    buf.reverseInPlace();
    pass(q, buf);
    buf.reverseInPlace();
    out.col(c) = buf.segment(pad, n);
  }
  return out;
}

Eigen::MatrixXd first_derivative(const Eigen::MatrixXd& x, double dt_s) {
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd d(n, x.cols());
  if (n < 3) return Eigen::MatrixXd::Zero(n, x.cols());
  d.middleRows(1, n - 2) = (x.bottomRows(n - 2) - x.topRows(n - 2)) / (2.0 * dt_s);
  d.row(0) = d.row(1);
  d.row(n - 1) = d.row(n - 2);
  return d;
}

Eigen::MatrixXd second_derivative(const Eigen::MatrixXd& x, double dt_s) {
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd d(n, x.cols());
  if (n < 3) return Eigen::MatrixXd::Zero(n, x.cols());
  d.middleRows(1, n - 2) = (x.bottomRows(n - 2) - 2.0 * x.middleRows(1, n - 2) + x.topRows(n - 2)) / (dt_s * dt_s);
  d.row(0) = d.row(1);
  d.row(n - 1) = d.row(n - 2);
  return d;
}

}  // namespace fj::sim::identify
