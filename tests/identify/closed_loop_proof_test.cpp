// The closed-loop proof at a reduced size (3-joint arm, 10 s of excitation): the controller
// starts from a model 30 % off (K, J and every link parameter, three_joint-excite-cia402; the
// plant has motor Coulomb and viscous friction), the
// excitation runs on the firmware path (CiA 402 drives, 2^17-count encoders, 500 us latency,
// 1 % frame loss), fj-identify reads the quantised log, and three_joint-move on the same
// hardware is tracked with the identified model against the exact one.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "fj/sim/identify/consistent_fit.hpp"
#include "fj/sim/identify/identify.hpp"
#include "fj/sim/identify/log.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/serial_chains.hpp"

namespace {

namespace fs = std::filesystem;
namespace id = fj::sim::identify;

constexpr int kProofJoints = 3;
const double kProofK[kProofJoints] = {3000, 5000, 2000};
const double kProofJ[kProofJoints] = {1.14, 4.75, 0.862};
const double kProofFc[kProofJoints] = {1.0, 2.0, 0.5};

std::string proof_arm() { return std::string(FJ_ROBOT_DIR) + "/three_joint_arm.urdf"; }

// t, ql_i, qm_i, tau_i with the positions as the encoders count them.
std::string encoder_csv(const fj::sim::TraceTable& tr) {
  const double link = 2 * M_PI / 131072.0, motor = 2 * M_PI / (131072.0 * 100.0);
  std::ostringstream s;
  s.precision(17);
  s << "t,ql_1,ql_2,ql_3,qm_1,qm_2,qm_3,tau_1,tau_2,tau_3\n";
  for (std::size_t r = 0; r < tr.rows(); ++r) {
    s << tr.at(r, tr.column("t"));
    for (int i = 1; i <= kProofJoints; ++i) s << "," << std::round(tr.at(r, tr.column("ql_" + std::to_string(i))) / link) * link;
    for (int i = 1; i <= kProofJoints; ++i) s << "," << std::round(tr.at(r, tr.column("qm_" + std::to_string(i))) / motor) * motor;
    for (int i = 1; i <= kProofJoints; ++i) s << "," << tr.at(r, tr.column("tau_" + std::to_string(i)));
    s << "\n";
  }
  return s.str();
}

// Per joint rms of the link tracking error over the whole run.
std::vector<double> rms_error(const fj::sim::TraceTable& tr) {
  std::vector<double> out;
  for (int i = 1; i <= kProofJoints; ++i) {
    double s = 0;
    for (std::size_t r = 0; r < tr.rows(); ++r) s += std::pow(tr.at(r, tr.column("el_" + std::to_string(i))), 2);
    out.push_back(std::sqrt(s / double(tr.rows())));
  }
  return out;
}

// fj-sim takes a controller model as factors on the truth (controller.model_scale). The
// dynamics depend on the base parameters only, so the identified model is expressed as the
// truth plus the smallest change (in each link's mass and radius-of-gyration scales) that gives
// the identified base parameters, changing only parameters that are not zero in the truth (a
// factor cannot move a zero).
std::vector<double> theta_scale_for(const fj::sim::ChainDescription& truth, const id::IdentifyResult& r) {
  const int P = 10 * kProofJoints, nb = r.base.count();
  Eigen::VectorXd theta(P), scale(P);
  for (int i = 0; i < kProofJoints; ++i) {
    const auto& p = truth.link_params[static_cast<std::size_t>(i)];
    theta.segment<10>(10 * i) = p;
    const double rho2 = (p(4) + p(7) + p(9)) / (2 * p(0));
    scale(10 * i) = p(0);
    scale.segment<3>(10 * i + 1).setConstant(p(0) * std::sqrt(rho2));
    scale.segment<6>(10 * i + 4).setConstant(p(0) * rho2);
  }
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nb, P);
  Eigen::VectorXd pi(nb);
  for (int j = 0; j < nb; ++j) {
    B(j, r.base.independent[static_cast<std::size_t>(j)]) = 1;
    for (std::size_t l = 0; l < r.base.dependent.size(); ++l)
      B(j, r.base.dependent[l]) = r.base.beta(j, static_cast<Eigen::Index>(l));
    pi(j) = r.base_parameters[static_cast<std::size_t>(j)].value;
  }
  for (int c = 0; c < P; ++c)
    if (theta(c) == 0.0) B.col(c).setZero();
  const Eigen::VectorXd z = (B * scale.asDiagonal()).completeOrthogonalDecomposition().solve(pi - B * theta);
  // The change reproduces the identified base parameters, except where only parameters that are
  // zero in the truth could: there the model keeps the truth's 0, which must be consistent with
  // the estimate. Measured: link_3's mcx, Ixy and Ixz (true 0) 0.5, 1.5 and 4.6 std from their
  // estimates (at most 6e-4 kg m^2), every other base parameter within 1e-14 std.
  const Eigen::VectorXd miss = B * scale.asDiagonal() * z - (pi - B * theta);
  for (int j = 0; j < nb; ++j) {
    const id::Estimate& e = r.base_parameters[static_cast<std::size_t>(j)];
    EXPECT_LT(std::abs(miss(j)), 5 * e.std) << r.base_names[static_cast<std::size_t>(j)];
  }
  std::vector<double> f(static_cast<std::size_t>(P), 1.0);
  for (int c = 0; c < P; ++c)
    if (theta(c) != 0.0) f[static_cast<std::size_t>(c)] = 1.0 + scale(c) * z(c) / theta(c);
  return f;
}

TEST(ClosedLoopProof, IdentifiesFromAMismatchedFirmwarePathRunAndTracksWithinOneAndAHalfOfTheExactModel) {
  fj::sim::enable_serial_chains();
  const fj::sim::Scenario excite = fj::sim::load_scenario(fj::sim::resolve_scenario_path("three_joint-excite-cia402"));
  const fj::sim::RunResult run = fj::sim::simulate(excite);
  ASSERT_FALSE(run.summary.value("diverged", true)) << run.summary.dump();
  const fs::path dir = fs::path(::testing::TempDir()) / "fj_identify_proof";
  fs::create_directories(dir);
  std::ofstream(dir / "log.csv") << encoder_csv(run.trace);

  const fj::sim::ChainDescription truth = fj::sim::load_urdf_chain(proof_arm());
  id::IdentifyOptions o;
  o.torque_delay_s = 500e-6;  // the bus latency
  const id::IdentifyResult r = id::identify(truth, id::read_log_csv((dir / "log.csv").string(), kProofJoints), o);
  for (int i = 0; i < kProofJoints; ++i) {
    SCOPED_TRACE("joint " + std::to_string(i + 1));
    const id::Estimate& K = r.stiffness_Nm_per_rad[static_cast<std::size_t>(i)];
    const id::Estimate& J = r.motor_inertia_kgm2[static_cast<std::size_t>(i)];
    std::printf("joint %d: deflection %.0f counts rms, K %.6g (%.2g %%), J %.6g (%.2g %%)\n", i + 1,
                r.deflection_rms_counts(i), K.value, 100 * (K.value / kProofK[i] - 1), J.value,
                100 * (J.value / kProofJ[i] - 1));
    // The goal: within 2 % where the spring deflects by 20 counts rms or more (every joint here:
    // measured 0.04 % and 0.07 % at worst), else within 5 % or not identified.
    const double tol = r.deflection_rms_counts(i) >= 20 ? 0.02 : 0.05;
    if (K.identified || r.deflection_rms_counts(i) >= 20) {
      EXPECT_NEAR(K.value / kProofK[i], 1.0, tol);
    }
    EXPECT_TRUE(J.identified) << J.reason;
    EXPECT_NEAR(J.value / kProofJ[i], 1.0, 0.02);
    // Coulomb friction within 10 % (measured 1.4 % at worst, joint 2).
    const id::Estimate& Fc = r.motor_coulomb_friction_Nm[static_cast<std::size_t>(i)];
    std::printf("joint %d: Coulomb %.4g N m (%.2g %%)\n", i + 1, Fc.value, 100 * (Fc.value / kProofFc[i] - 1));
    EXPECT_TRUE(Fc.identified) << Fc.reason;
    EXPECT_NEAR(Fc.value / kProofFc[i], 1.0, 0.1);
  }

  // Track three_joint-move on the same hardware: exact model, the excitation's 30 % error, and
  // the identified model.
  fj::sim::Scenario move = fj::sim::load_scenario(fj::sim::resolve_scenario_path("three_joint-move"));
  move.path = excite.path;
  move.hardware = excite.hardware;
  const std::vector<double> exact = rms_error(fj::sim::simulate(move).trace);
  fj::sim::Scenario wrong = move;
  wrong.controller.K_scale = excite.controller.K_scale;
  wrong.controller.J_scale = excite.controller.J_scale;
  wrong.controller.theta_scale = excite.controller.theta_scale;
  const std::vector<double> mismatched = rms_error(fj::sim::simulate(wrong).trace);
  fj::sim::Scenario ident = move;
  for (int i = 0; i < kProofJoints; ++i) {
    ident.controller.K_scale.push_back(r.stiffness_Nm_per_rad[static_cast<std::size_t>(i)].value / kProofK[i]);
    ident.controller.J_scale.push_back(r.motor_inertia_kgm2[static_cast<std::size_t>(i)].value / kProofJ[i]);
  }
  ident.controller.theta_scale = theta_scale_for(truth, r);
  const fj::sim::RunResult tracked = fj::sim::simulate(ident);
  ASSERT_FALSE(tracked.summary.value("diverged", true)) << tracked.summary.dump();
  const std::vector<double> identified = rms_error(tracked.trace);
  // The model error matters on this move: joint 2 tracks 17 times worse with it (measured).
  EXPECT_GT(mismatched[1], 5 * exact[1]);
  for (int i = 0; i < kProofJoints; ++i) {
    std::printf("joint %d: tracking rms exact %.3g, 30 %% off %.3g, identified %.3g rad\n", i + 1,
                exact[static_cast<std::size_t>(i)], mismatched[static_cast<std::size_t>(i)],
                identified[static_cast<std::size_t>(i)]);
    EXPECT_LE(identified[static_cast<std::size_t>(i)], 1.5 * exact[static_cast<std::size_t>(i)]) << "joint " << i + 1;
  }
}

}  // namespace
