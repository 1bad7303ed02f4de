#pragma once
// Velocity from positions only: a second-order tracking loop (a "PLL" in drive firmware terms,
// an alpha-beta filter in tracking terms). Every tick it predicts x^ += T v^; when a new position
// x arrives it corrects with the residual r = x - x^:
//   x^ += T kp r,   v^ += T ki r,     kp = 2 w,  ki = w^2.
// In continuous time this is H(s) = (2 w s + w^2) / (s + w)^2 from x to x^: critically damped,
// unit DC gain, zero steady-state error on a constant-velocity ramp, -3 dB at about 2.5 w.
// The velocity output is H(s) s x: a differentiator rolled off above w.
// Stability of the discrete loop needs w T well below 1; the options validator enforces
// w T <= 0.5 (at 1 kHz: w <= 500 rad/s, about 80 Hz). Default bandwidth_rad_s = 2 pi 40 (about
// 250 rad/s): a 2^14 count/rev quantum (3.8e-4 rad) then gives velocity noise ~0.1 rad/s rms
// (bench: tests/loop/velocity_estimator_test.cpp measures it), against ~0.4 rad/s by differencing.
#include <cmath>

namespace fj {

template <class T>
class VelocityEstimator {
 public:
  void configure(T bandwidth_rad_s, T period_s) {
    kp_ = T(2) * bandwidth_rad_s;
    ki_ = bandwidth_rad_s * bandwidth_rad_s;
    period_s_ = period_s;
  }

  void reset(T position) {
    x_ = position;
    v_ = T(0);
    initialised_ = true;
  }

  // Forget the estimate, keep the gains: the next correct() initialises again.
  void clear() {
    x_ = T(0);
    v_ = T(0);
    initialised_ = false;
  }

  bool initialised() const { return initialised_; }

  // Once per tick, before any correction of that tick.
  void predict() { x_ += period_s_ * v_; }

  // A new position sample (the first one initialises the estimate).
  void correct(T position) {
    if (!initialised_) {
      reset(position);
      return;
    }
    const T r = position - x_;
    x_ += period_s_ * kp_ * r;
    v_ += period_s_ * ki_ * r;
  }

  T position() const { return x_; }
  T velocity() const { return v_; }

 private:
  T kp_ = T(0);
  T ki_ = T(0);
  T period_s_ = T(0);
  T x_ = T(0);
  T v_ = T(0);
  bool initialised_ = false;
};

}  // namespace fj
