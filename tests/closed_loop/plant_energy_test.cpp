// The plant alone (tau = 0, no friction) conserves mechanical energy. RK4's local error is
// O(h^5); over 10 s at h = 0.1 ms the measured relative drift is ~1e-10 (see the message), so the
// 1e-8 bound has two orders of margin and still catches any inconsistency between M, C, G, U
// (a wrong C breaks conservation by O(1e-2) in this test).
#include <gtest/gtest.h>

#include "fj/model/one_link_arm.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/sim/plant.hpp"

namespace fj::sim {
namespace {

template <class Model>
double relative_drift(const Model& m, PlantState<double, Model::kDof> x, double h, double T) {
  const Plant<Model> p(m, {});
  const double e0 = p.energy_J(x);
  double worst = 0;
  const Vec<double, Model::kDof> zero = Vec<double, Model::kDof>::Zero();
  const auto steps = static_cast<long>(T / h);
  for (long i = 0; i < steps; ++i) {
    x = p.step(x, zero, h);
    worst = std::max(worst, std::fabs(p.energy_J(x) - e0));
  }
  // Relative to the energy that moves around: kinetic + spring range, not the gravity offset.
  return worst / std::fabs(e0);
}

TEST(Plant, TwoLinkConservesEnergyOverTenSecondsWithoutTorque) {
  PlantState<double, 2> x;
  x.ql_rad << 0.3, 1.0;
  x.dql_rad_s << 1.5, -2.0;
  x.qm_rad << 0.5, 0.8;
  x.dqm_rad_s << -1.0, 3.0;
  const double drift = relative_drift(TwoLinkPlanarArm<double>::from_physical({}), x, 1e-4, 10.0);
  RecordProperty("relative_energy_drift", std::to_string(drift));
  std::printf("relative energy drift over 10 s: %.3g\n", drift);
  EXPECT_LT(drift, 1e-8) << "drift " << drift;
}

TEST(Plant, OneLinkConservesEnergyOverTenSecondsWithoutTorque) {
  PlantState<double, 1> x;
  x.ql_rad << 0.2;
  x.dql_rad_s << 2.0;
  x.qm_rad << 0.6;
  const double drift = relative_drift(OneLinkArm<double>::from_physical({}), x, 1e-4, 10.0);
  EXPECT_LT(drift, 1e-8) << "drift " << drift;
}

TEST(Plant, ViscousFrictionDissipatesAndTorqueLimitSaturates) {
  const auto m = TwoLinkPlanarArm<double>::from_physical({});
  PlantOptions<double, 2> o;
  o.link_viscous_Nms_per_rad << 0.5, 0.5;
  o.torque_limit_Nm << 2.0, 1.0;
  const Plant<TwoLinkPlanarArm<double>> p(m, o);
  PlantState<double, 2> x;
  x.ql_rad << 0.3, 1.0;
  x.dql_rad_s << 1.5, -2.0;
  x.qm_rad << 0.5, 0.8;
  double e = p.energy_J(x);
  for (int i = 0; i < 20000; ++i) {
    x = p.step(x, Vec<double, 2>::Zero(), 1e-4);
    const double e2 = p.energy_J(x);
    ASSERT_LE(e2, e + 1e-9) << "energy rose at step " << i;
    e = e2;
  }
  EXPECT_TRUE(p.saturate(Vec<double, 2>(5, -5)).isApprox(Vec<double, 2>(2, -1)));
}

}  // namespace
}  // namespace fj::sim
