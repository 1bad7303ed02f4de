// fj-identify on logs the simulator makes: the 3-joint arm tracking one sinusoid per joint
// (three_joint-excite), its positions quantised as 2^17-count link encoders and 2^17-count motor
// encoders behind a 100:1 gear would read them. Identified, then checked against the truth: K,
// J and the motor viscous friction, the consistent URDF, the rigid-body torque on a trajectory
// the identification never saw (three_joint-move), and the tool's refusals of bad logs.
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fj/sim/identify/consistent_fit.hpp"
#include "fj/sim/identify/identify.hpp"
#include "fj/sim/identify/log.hpp"
#include "fj/sim/identify/output.hpp"
#include "fj/sim/robots/physical_consistency.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/serial_chains.hpp"

namespace {

namespace fs = std::filesystem;
namespace id = fj::sim::identify;

constexpr int kJoints = 3;
const std::array<double, kJoints> kTrueK{3000, 5000, 2000};      // three_joint-excite.yaml
const std::array<double, kJoints> kTrueJ{1.14, 4.75, 0.862};
const std::array<double, kJoints> kTrueFv{0.5, 1.0, 0.3};
const double kLinkCount_rad = 2 * M_PI / 131072.0;               // 2^17 counts per turn
const double kMotorCount_rad = 2 * M_PI / (131072.0 * 100.0);    // 2^17 per motor turn, 100:1

std::string robot_path() { return std::string(FJ_ROBOT_DIR) + "/three_joint_arm.urdf"; }

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("fj_identify_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fj::sim::RunResult run(const std::string& scenario) {
  fj::sim::enable_serial_chains();
  return fj::sim::simulate(fj::sim::load_scenario(fj::sim::resolve_scenario_path(scenario)));
}

// The trace's t, ql_i, qm_i, tau_i (positions quantised to the encoders' counts) and one column
// fj-identify must ignore, as CSV.
std::string quantised_csv(const fj::sim::TraceTable& tr) {
  std::ostringstream s;
  s.precision(17);
  s << "t";
  for (const char* b : {"ql_", "qm_", "tau_"})
    for (int i = 1; i <= kJoints; ++i) s << "," << b << i;
  s << ",ignored\n";
  for (std::size_t r = 0; r < tr.rows(); ++r) {
    s << tr.at(r, tr.column("t"));
    for (int i = 1; i <= kJoints; ++i)
      s << "," << std::round(tr.at(r, tr.column("ql_" + std::to_string(i))) / kLinkCount_rad) * kLinkCount_rad;
    for (int i = 1; i <= kJoints; ++i)
      s << "," << std::round(tr.at(r, tr.column("qm_" + std::to_string(i))) / kMotorCount_rad) * kMotorCount_rad;
    for (int i = 1; i <= kJoints; ++i) s << "," << tr.at(r, tr.column("tau_" + std::to_string(i)));
    s << ",nan\n";
  }
  return s.str();
}

struct Identified {
  fs::path dir, log;
  id::IdentifyResult result;
  id::ConsistentFit fit;
};

// three_joint-excite, logged, identified and written once for every test.
const Identified& excite() {
  static const Identified once = [] {
    Identified x;
    x.dir = scratch("excite");
    x.log = x.dir / "log.csv";
    std::ofstream(x.log) << quantised_csv(run("three_joint-excite").trace);
    const fj::sim::ChainDescription robot = fj::sim::load_urdf_chain(robot_path());
    x.result = id::identify(robot, id::read_log_csv(x.log.string(), kJoints));
    x.fit = id::fit_consistent_inertials(robot, x.result);
    id::write_consistent_urdf(robot_path(), robot, x.fit, (x.dir / "robot.urdf").string());
    return x;
  }();
  return once;
}

TEST(IdentifyFromAQuantisedLog, FindsStiffnessMotorInertiaAndViscousFrictionOfEveryJoint) {
  const id::IdentifyResult& r = excite().result;
  for (int i = 0; i < kJoints; ++i) {
    SCOPED_TRACE("joint " + std::to_string(i + 1));
    const id::Estimate& K = r.stiffness_Nm_per_rad[static_cast<std::size_t>(i)];
    const id::Estimate& J = r.motor_inertia_kgm2[static_cast<std::size_t>(i)];
    const id::Estimate& Fv = r.motor_viscous_friction_Nms_per_rad[static_cast<std::size_t>(i)];
    ASSERT_TRUE(K.identified) << K.reason;
    ASSERT_TRUE(J.identified) << J.reason;
    ASSERT_TRUE(Fv.identified) << Fv.reason;
    // Measured: K within 0.03 %, J within 0.06 %, F_v within 0.4 % (joint 1, 2.7 std).
    EXPECT_NEAR(K.value, kTrueK[static_cast<std::size_t>(i)], 2e-3 * kTrueK[static_cast<std::size_t>(i)]);
    EXPECT_NEAR(J.value, kTrueJ[static_cast<std::size_t>(i)], 2e-3 * kTrueJ[static_cast<std::size_t>(i)]);
    EXPECT_NEAR(Fv.value, kTrueFv[static_cast<std::size_t>(i)], 1e-2 * kTrueFv[static_cast<std::size_t>(i)]);
    // The standard deviations describe the error: within 4 of them (measured at most 2.7).
    EXPECT_LT(std::abs(K.value - kTrueK[static_cast<std::size_t>(i)]), 4 * K.std);
    EXPECT_LT(std::abs(J.value - kTrueJ[static_cast<std::size_t>(i)]), 4 * J.std);
    EXPECT_LT(std::abs(Fv.value - kTrueFv[static_cast<std::size_t>(i)]), 4 * Fv.std);
    std::printf("joint %d: K %.6g (%.2g std), J %.6g (%.2g std), Fv %.6g (%.2g std)\n", i + 1, K.value,
                (K.value - kTrueK[static_cast<std::size_t>(i)]) / K.std, J.value,
                (J.value - kTrueJ[static_cast<std::size_t>(i)]) / J.std, Fv.value,
                (Fv.value - kTrueFv[static_cast<std::size_t>(i)]) / Fv.std);
    // The plant has no Coulomb friction: reported as not identified, with the reason.
    const id::Estimate& Fc = r.motor_coulomb_friction_Nm[static_cast<std::size_t>(i)];
    EXPECT_FALSE(Fc.identified);
    EXPECT_NE(Fc.reason.find("not distinguishable from zero"), std::string::npos) << Fc.reason;
  }
  EXPECT_LT(r.condition_number, 1e3);  // measured 384
}

// The consistent fit says why it did not converge. A diagonal inertia of the estimate made
// negative (-10 times its value, to 0.1 % of it) is beyond every consistent body: the fit ends
// at the boundary, far in std from it, and is not reported as converged; the true estimate is.
TEST(IdentifyFromAQuantisedLog, ConsistentFitReportsAnUnreachableEstimateAsNotConverged) {
  const Identified& x = excite();
  EXPECT_EQ(x.fit.status, "converged");
  EXPECT_TRUE(x.fit.reason.empty()) << x.fit.reason;
  id::IdentifyResult r = x.result;
  std::size_t k = r.base_names.size();
  for (std::size_t j = 0; j < r.base_names.size(); ++j) {
    const std::string& n = r.base_names[j];
    if (n.size() > 4 && n.compare(n.size() - 4, 4, ".Izz") == 0 && r.base_parameters[j].value > 0) k = j;
  }
  ASSERT_LT(k, r.base_names.size());
  r.base_parameters[k].value *= -10;
  r.base_parameters[k].std = 1e-3 * std::abs(r.base_parameters[k].value);
  const fj::sim::ChainDescription robot = fj::sim::load_urdf_chain(robot_path());
  const id::ConsistentFit fit = id::fit_consistent_inertials(robot, r);
  EXPECT_FALSE(fit.converged) << fit.report;
  EXPECT_NE(fit.status, "converged");
  EXPECT_NE(fit.reason.find("Ceres did not converge"), std::string::npos) << fit.reason;
  EXPECT_GT(fit.max_base_error_std, 100.0);
  std::printf("%s: %s; %s (%.3g std)\n", r.base_names[k].c_str(), fit.status.c_str(), fit.reason.c_str(),
              fit.max_base_error_std);
}

TEST(IdentifyFromAQuantisedLog, WritesAConsistentUrdfWhoseBaseParametersAreTheEstimate) {
  const Identified& x = excite();
  ASSERT_TRUE(x.fit.converged) << x.fit.report;
  // Strictly positive-definite pseudo-inertias (the log-Cholesky fit's promise), and the loader,
  // which refuses physically inconsistent inertials, reads the file.
  const fj::sim::ChainDescription out = fj::sim::load_urdf_chain((x.dir / "robot.urdf").string());
  ASSERT_EQ(out.dof(), kJoints);
  Eigen::VectorXd theta(10 * kJoints);
  for (int i = 0; i < kJoints; ++i) {
    const auto& p = out.link_params[static_cast<std::size_t>(i)];
    theta.segment<10>(10 * i) = p;
    const Eigen::Matrix4d P = fj::sim::pseudo_inertia(p);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(P).eigenvalues().minCoeff(), 0.0) << "link " << i + 1;
  }
  // The project's consistency check (the loader applies it too) finds nothing to report.
  EXPECT_TRUE(fj::sim::chain_violations(theta, out.link_names).empty());
  // Every base parameter of the written file (printed to 10 digits) within 0.01 std of the estimate.
  const Eigen::VectorXd pb = x.result.base.base_theta(theta);
  for (int j = 0; j < x.result.base.count(); ++j) {
    const id::Estimate& e = x.result.base_parameters[static_cast<std::size_t>(j)];
    EXPECT_LT(std::abs(pb(j) - e.value), 0.01 * e.std + 1e-9 * std::abs(e.value)) << x.result.base_names[static_cast<std::size_t>(j)];
  }
}

TEST(IdentifyFromAQuantisedLog, PredictsTheRigidBodyTorqueOfATrajectoryItNeverSaw) {
  const Identified& x = excite();
  const fj::sim::TraceTable tr = run("three_joint-move").trace;
  const Eigen::Index n = static_cast<Eigen::Index>(tr.rows()) - 2;
  Eigen::MatrixXd q(n, kJoints), dq(n, kJoints), ddq(n, kJoints);
  const double dt = tr.at(1, 0) - tr.at(0, 0);
  for (Eigen::Index k = 0; k < n; ++k)
    for (int i = 0; i < kJoints; ++i) {
      const std::size_t r = static_cast<std::size_t>(k + 1);
      const std::string j = std::to_string(i + 1);
      q(k, i) = tr.at(r, tr.column("ql_" + j));
      dq(k, i) = tr.at(r, tr.column("dql_" + j));
      ddq(k, i) = (tr.at(r + 1, tr.column("dql_" + j)) - tr.at(r - 1, tr.column("dql_" + j))) / (2 * dt);
    }
  const Eigen::MatrixXd truth = id::rigid_body_torque_Nm(fj::sim::load_urdf_chain(robot_path()), 9.81, q, dq, ddq);
  const Eigen::MatrixXd urdf =
      id::rigid_body_torque_Nm(fj::sim::load_urdf_chain((x.dir / "robot.urdf").string()), 9.81, q, dq, ddq);
  const Eigen::MatrixXd base =
      id::base_torque_Nm(fj::sim::load_urdf_chain(robot_path()), x.result, 9.81, q, dq, ddq);
  for (int i = 0; i < kJoints; ++i) {
    const double rms = truth.col(i).norm();
    std::printf("joint %d: rigid-body torque error rms / rms: URDF %.3g, base parameters %.3g\n", i + 1,
                (urdf.col(i) - truth.col(i)).norm() / rms, (base.col(i) - truth.col(i)).norm() / rms);
    // The goal is 3 % rms per joint; measured 3.0e-4, 1.9e-3 and 1.0e-4, URDF and base alike.
    EXPECT_LT((urdf.col(i) - truth.col(i)).norm() / rms, 1e-2) << "joint " << i + 1;
    EXPECT_LT((base.col(i) - truth.col(i)).norm() / rms, 1e-2) << "joint " << i + 1;
  }
}

TEST(IdentifyFromAQuantisedLog, ReportsAStiffnessAsNotIdentifiedWhenTheSpringBarelyDeflects) {
  // three_joint-move deflects joint 1's spring by about 10 link-encoder counts rms.
  const fs::path d = scratch("move");
  std::ofstream(d / "log.csv") << quantised_csv(run("three_joint-move").trace);
  const id::IdentifyResult r =
      id::identify(fj::sim::load_urdf_chain(robot_path()), id::read_log_csv((d / "log.csv").string(), kJoints));
  const id::Estimate& K1 = r.stiffness_Nm_per_rad[0];
  EXPECT_FALSE(K1.identified);
  EXPECT_NE(K1.reason.find("deflection stays within"), std::string::npos) << K1.reason;
  EXPECT_LT(r.deflection_rms_counts(0), 20.0);
  // model.json gives no number for it, and its reason.
  const nlohmann::json j = id::model_json(r, {}, {});
  EXPECT_TRUE(j["stiffness_Nm_per_rad"][0].is_null());
  EXPECT_EQ(j["stiffness_Nm_per_rad_not_identified"][0].get<std::string>(), K1.reason);
  // ... and the fragment leaves the key out, naming the joint.
  const std::string frag = id::scenario_fragment(r, {});
  EXPECT_NE(frag.find("# stiffness_Nm_per_rad left out: joint 1 not identified"), std::string::npos) << frag;
}

struct ToolRun {
  int status;
  std::string output;
};

ToolRun run_tool(const fs::path& log, const fs::path& out, const std::string& extra = {}) {
  const std::string cmd = std::string(FJ_IDENTIFY_BIN) + " --robot " + robot_path() + " --log " + log.string() +
                          " --out " + out.string() + " " + extra + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string text;
  std::array<char, 4096> buf{};
  while (p && std::fgets(buf.data(), static_cast<int>(buf.size()), p)) text += buf.data();
  const int st = p ? pclose(p) : -1;
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, text};
}

TEST(FjIdentifyTool, WritesModelUrdfAndAFragmentThatTheScenarioParserReads) {
  const Identified& x = excite();
  const fs::path out = scratch("tool");
  const ToolRun t = run_tool(x.log, out, "--scenario-template " + fj::sim::resolve_scenario_path("three_joint-excite"));
  ASSERT_EQ(t.status, 0) << t.output;
  nlohmann::json j;
  std::ifstream(out / "model.json") >> j;
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_NEAR(j["stiffness_Nm_per_rad"][i].get<double>(), kTrueK[static_cast<std::size_t>(i)],
                2e-3 * kTrueK[static_cast<std::size_t>(i)]);
    EXPECT_GT(j["motor_inertia_kgm2_std"][i].get<double>(), 0.0);
  }
  EXPECT_TRUE(j["condition_number"].is_number());
  EXPECT_EQ(j["base_parameters"].size(), static_cast<std::size_t>(x.result.base.count()));
  // The scenario written from the template runs in fj-sim's parser with the identified model.
  const fj::sim::Scenario s = fj::sim::load_scenario((out / "scenario.yaml").string());
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_NEAR(s.model.stiffness_Nm_per_rad[static_cast<std::size_t>(i)], kTrueK[static_cast<std::size_t>(i)],
                2e-3 * kTrueK[static_cast<std::size_t>(i)]);
    EXPECT_NEAR(s.plant.motor_viscous_Nms_per_rad[static_cast<std::size_t>(i)], kTrueFv[static_cast<std::size_t>(i)],
                1e-2 * kTrueFv[static_cast<std::size_t>(i)]);
  }
  EXPECT_EQ(fs::path(s.model.urdf), fs::absolute(out / "robot.urdf").lexically_normal());
  // The fragment parses as YAML with the model's keys (its sections are merged by the user).
  std::ifstream f(out / "scenario_fragment.yaml");
  const std::string frag((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(frag.find("stiffness_Nm_per_rad: ["), std::string::npos) << frag;
  EXPECT_NE(frag.find("motor_viscous_Nms_per_rad: ["), std::string::npos) << frag;
}

// A copy of the good log with `edit` applied to its lines (0: the header).
fs::path bad_log(const std::string& name, const std::function<void(std::vector<std::string>&)>& edit) {
  std::ifstream in(excite().log);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  edit(lines);
  const fs::path p = scratch("bad_" + name) / "log.csv";
  std::ofstream out(p);
  for (const auto& l : lines) out << l << "\n";
  return p;
}

void expect_refused(const fs::path& log, const std::string& message) {
  const ToolRun t = run_tool(log, log.parent_path() / "out");
  EXPECT_EQ(t.status, 2) << t.output;
  EXPECT_NE(t.output.find(message), std::string::npos) << t.output;
  EXPECT_FALSE(fs::exists(log.parent_path() / "out" / "model.json"));
}

TEST(FjIdentifyTool, RefusesALogWithoutAColumnItNeeds) {
  expect_refused(bad_log("columns", [](auto& l) { l[0].replace(l[0].find("qm_2"), 4, "qx_2"); }), "no column 'qm_2'");
}

TEST(FjIdentifyTool, RefusesALogWithANaN) {
  expect_refused(bad_log("nan", [](auto& l) {
                   // Field 7 is tau_1 (t, ql_1..3, qm_1..3, tau_1, ...).
                   std::string& r = l[500];
                   std::size_t a = 0;
                   for (int f = 0; f < 7; ++f) a = r.find(',', a) + 1;
                   r = r.substr(0, a) + "nan" + r.substr(r.find(',', a));
                 }),
                 "column 'tau_1': nan (not finite)");
}

TEST(FjIdentifyTool, RefusesALogWhoseTimeGoesBack) {
  expect_refused(bad_log("time", [](auto& l) { std::swap(l[300], l[301]); }), "time not strictly increasing");
}

TEST(FjIdentifyTool, RefusesALogTooShortForTheFilter) {
  expect_refused(bad_log("short", [](auto& l) { l.resize(800); }), "too short");
}

TEST(FjIdentifyTool, RefusesALogInWhichNothingMoves) {
  expect_refused(bad_log("still", [](auto& l) {
                   // Every row's positions and torques those of the first row, time kept.
                   const std::string first = l[1].substr(l[1].find(','));
                   for (std::size_t k = 1; k < l.size(); ++k) l[k] = l[k].substr(0, l[k].find(',')) + first;
                 }),
                 "no excitation");
}

}  // namespace
