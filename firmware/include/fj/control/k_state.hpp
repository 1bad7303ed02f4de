#pragma once
// The scalar state k of the paper's (8), shared by the nonadaptive and adaptive laws:
//   k' = (1/k) g,  g = tau_l (k |s|^2 - eps) / (|s|^2 + eps),   for k != 0
//   k' = delta                                                  for k  = 0.
// It is exactly what makes V' = -s_l'K_l s_l - s_m'K_m s_m: the (1/2)k^2 term of V absorbs g.
//
// Discretisation (KIntegration::kEnergy, the default): the right-hand side is singular at k = 0,
// but d/dt (k^2/2) = g is not. We integrate z = k^2/2 with explicit Euler, z+ = z + T g, and
// keep the sign of k (k cannot change sign without passing through 0). If z+ <= 0, k reached
// zero inside the step: the paper's rule applies, k' = delta, so k+ = delta T, and we count the
// event and accumulate -z+ as the energy the k channel could not absorb (V rose by that much;
// Theorem 1's V' <= 0 does not hold across the event). KIntegration::kEuler is the naive
// k+ = k + T g / k, with the k = 0 rule only for k exactly 0 as printed; it is kept to show
// what the singularity does to a plain discretisation.
#include <cmath>
#include <cstdint>

namespace fj {

enum class KIntegration : std::uint8_t { kEnergy = 0, kEuler = 1 };

template <class T>
struct KStatus {
  T k = T(0);
  T min_abs_k = T(0);            // smallest |k| seen since reset
  std::uint32_t zero_events = 0; // ticks in which k reached 0 and the delta rule fired
  T energy_deficit = T(0);       // sum of -z+ over zero events [units of V]
};

template <class T>
class KState {
 public:
  void reset(T k0) {
    status_ = {};
    status_.k = k0;
    status_.min_abs_k = std::fabs(k0);
  }

  T k() const { return status_.k; }
  const KStatus<T>& status() const { return status_; }

  // g of the header comment: the rate of k^2/2 demanded by the Lyapunov design.
  static T energy_rate(T k, T tau_l, T s_norm2, T epsilon) {
    return tau_l * (k * s_norm2 - epsilon) / (s_norm2 + epsilon);
  }

  void integrate(T g, T delta, T period_s, KIntegration method) {
    T& k = status_.k;
    if (k == T(0)) {
      k = delta * period_s;
      ++status_.zero_events;
    } else if (method == KIntegration::kEnergy) {
      const T z_next = T(0.5) * k * k + period_s * g;
      if (z_next > T(0)) {
        k = std::copysign(std::sqrt(T(2) * z_next), k);
      } else {
        status_.energy_deficit -= z_next;
        ++status_.zero_events;
        k = delta * period_s;
      }
    } else {
      k += period_s * g / k;
    }
    const T a = std::fabs(k);
    if (a < status_.min_abs_k) status_.min_abs_k = a;
  }

 private:
  KStatus<T> status_{};
};

}  // namespace fj
