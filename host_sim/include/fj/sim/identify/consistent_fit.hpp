#pragma once
// Physically consistent link inertials whose base parameters equal an estimate (host only).
//
// Each link's ten parameters come from the log-Cholesky parametrisation of its 4x4
// pseudo-inertia (Rucker & Wensing, "Smooth parameterization of rigid-body inertia", RA-L 7(2),
// 2022): P = U U^T with
//   U = e^a [ e^d1 s12 s13 t1 ; 0 e^d2 s23 t2 ; 0 0 e^d3 t3 ; 0 0 0 1 ],
// so every parameter vector is a positive-definite P: mass > 0, and principal moments positive
// and strictly within the triangle inequality. Ceres minimises
//   sum_j ((B theta)_j - pi_j)^2 / std_j^2  +  w sum_c ((theta_c - theta0_c) / scale_c)^2
// over the 10 N log-Cholesky coordinates: B theta the base parameters of theta
// (BaseParameters::base_theta), pi and std the estimate, theta0 the prior (the input URDF's
// inertials, started from) and scale_c its mass, m rho and m rho^2 per link (rho its radius of
// gyration about the link origin). The prior term only fixes what the data cannot see (the
// directions outside the base parameters); its weight w = 1e-4 is small beside one standard
// deviation of any base parameter.
#include <string>
#include <vector>

#include "fj/sim/identify/identify.hpp"

namespace fj::sim::identify {

struct ConsistentFit {
  std::vector<Vec<double, spatial::kBodyParams>> link_params;  // per moving link, its own frame
  double max_base_error_std = 0.0;  // max over base parameters of |(B theta)_j - pi_j| / std_j
  bool converged = false;           // Ceres' last continuation step met its tolerances
  // "converged"; "boundary": not converged, and some link ends with a pseudo-inertia singular to
  // 1e-8 of its trace (the nearest consistent body is flat or degenerate, reached by the
  // log-Cholesky coordinates only in the limit); "not converged" otherwise.
  std::string status;
  std::string reason;                          // empty when converged
  std::vector<std::string> boundary_links;     // the links at the boundary
  std::vector<double> min_eigenvalue_over_trace;  // per link, of its fitted pseudo-inertia
  std::string report;               // Ceres' brief report
};

// Throws std::runtime_error when a prior link's pseudo-inertia is not positive definite and
// cannot be made so (mass <= 0).
ConsistentFit fit_consistent_inertials(const ChainDescription& prior, const IdentifyResult& estimate,
                                       double prior_weight = 1e-4);

// The ten parameters of a pseudo-inertia's log-Cholesky coordinates (exposed for tests).
Vec<double, spatial::kBodyParams> params_from_log_cholesky(const double* xi);

}  // namespace fj::sim::identify
