#pragma once
// Gains of the paper's laws (7)-(8) and (11), with the paper's Section 5 values as defaults
// where it gives them (Lambda_l = 2I, Lambda_m = 3I, eps = 0.5, r = 150, Gamma_theta = 0.5 I,
// Gamma_J = Gamma_K = 0.1 I). The paper leaves K_l, K_m, delta and k(0) open; the defaults here
// are the values of our scenarios (justified in host_sim/scenarios/*.yaml and docs).
#include "fj/config_status.hpp"
#include "fj/control/k_state.hpp"
#include "fj/math/checks.hpp"
#include "fj/math/types.hpp"

namespace fj {

template <class T, int N>
struct TrackingGains {
  SquareMat<T, N> Lambda_l = T(2) * SquareMat<T, N>::Identity();
  SquareMat<T, N> Lambda_m = T(3) * SquareMat<T, N>::Identity();
  SquareMat<T, N> K_l = T(10) * SquareMat<T, N>::Identity();
  SquareMat<T, N> K_m = T(10) * SquareMat<T, N>::Identity();
  T epsilon = T(0.5);
  T delta = T(1);
  T k0 = T(1);
  KIntegration k_integration = KIntegration::kEnergy;

  ConfigStatus validate() const {
    return first_error({check_spd(Lambda_l, "gains.Lambda_l"),
                        check_spd(Lambda_m, "gains.Lambda_m"), check_spd(K_l, "gains.K_l"),
                        check_spd(K_m, "gains.K_m"),
                        check_finite_positive(epsilon, "gains.epsilon"),
                        !std::isfinite(delta) ? ConfigStatus{ConfigError::kNonFinite, "gains.delta"}
                        : delta == T(0)       ? ConfigStatus{ConfigError::kZero, "gains.delta"}
                                              : ConfigStatus{},
                        std::isfinite(k0) ? ConfigStatus{}
                                          : ConfigStatus{ConfigError::kNonFinite, "gains.k0"}});
  }
};

template <class T, int N, int P>
struct AdaptationGains {
  SquareMat<T, P> Gamma_theta = T(0.5) * SquareMat<T, P>::Identity();
  SquareMat<T, N> Gamma_J = T(0.1) * SquareMat<T, N>::Identity();
  SquareMat<T, N> Gamma_K = T(0.1) * SquareMat<T, N>::Identity();
  T r = T(150);  // stands in for the unknown stiffness in q_md-hat = W_d theta-hat / r + q_ld

  ConfigStatus validate() const {
    return first_error({check_spd(Gamma_theta, "gains.Gamma_theta"),
                        check_spd(Gamma_J, "gains.Gamma_J"), check_spd(Gamma_K, "gains.Gamma_K"),
                        check_finite_positive(r, "gains.r")});
  }
};

// The initial parameter estimates of the adaptive law.
template <class T, int N, int P>
struct InitialEstimates {
  Vec<T, P> theta_hat = Vec<T, P>::Zero();
  Vec<T, N> J_hat = Vec<T, N>::Zero();
  Vec<T, N> K_hat = Vec<T, N>::Zero();

  ConfigStatus validate() const {
    return first_error({check_finite(theta_hat, "estimates.theta_hat0"),
                        check_finite(J_hat, "estimates.J_hat0"),
                        check_finite(K_hat, "estimates.K_hat0")});
  }
};

}  // namespace fj
