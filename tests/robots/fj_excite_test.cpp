// fj-excite (host_sim/src/fj_excite_main.cpp) on the 3-joint arm: the written trajectory starts
// and ends at rest, stays within the URDF's position and effort limits and a tighter velocity
// limit given on the command line (checked here on a grid of its own, 16 times the tool's), its
// condition number is below the start guess's, and the fragment pasted into a scenario is the
// trajectory fj-sim follows. Bad input exits 2 with a message.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "fj/sim/builders.hpp"
#include "fj/sim/robots/chain_description.hpp"
#include "fj/sim/robots/identification_regressor.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/trajectory/fourier_series.hpp"

namespace fj::sim {
namespace excite_test {

const std::string kRobots = FJ_ROBOT_DIR;
const std::filesystem::path kDir = std::filesystem::temp_directory_path() / "fj_excite_test";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct ToolRun {
  int rc;
  std::string out, err;
};

ToolRun run(const std::string& args) {
  std::filesystem::create_directories(kDir);
  const std::string o = (kDir / "stdout.txt").string(), e = (kDir / "stderr.txt").string();
  const int rc = std::system((std::string(FJ_EXCITE_BIN) + " " + args + " >" + o + " 2>" + e).c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(o), slurp(e)};
}

FourierSeries<double, 3> read_series(const YAML::Node& t) {
  FourierSeries<double, 3> f;
  f.period_s = t["period_s"].as<double>();
  f.harmonics = static_cast<int>(t["a"][0].size());
  for (int i = 0; i < 3; ++i) {
    f.q0_rad(i) = t["q0_rad"][i].as<double>();
    for (int l = 0; l < f.harmonics; ++l) {
      f.a_rad_s(i, l) = t["a"][i][l].as<double>();
      f.b_rad_s(i, l) = t["b"][i][l].as<double>();
    }
  }
  return f;
}

TEST(FjExcite, ThreeJointArmWithinLimitsAtRestAndBetterConditionedThanItsStart) {
  const std::string out = (kDir / "three.yaml").string();
  constexpr double kVmax = 1.0;  // tighter than the URDF's 1.5 rad/s
  const ToolRun r = run("--robot " + kRobots + "/three_joint_arm.urdf --period 8 --harmonics 4 --evaluations 400 " +
                    "--max-velocity-rad-s 1.0 --out " + out);
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double cond = j.at("condition_number").get<double>(), cond0 = j.at("initial_condition_number").get<double>();
  EXPECT_TRUE(std::isfinite(cond));
  EXPECT_LT(cond, 0.8 * cond0) << "optimised " << cond << ", start " << cond0;
  EXPECT_FALSE(j.at("kept_initial_guess").get<bool>());

  const std::string text = slurp(out);
  const YAML::Node t = YAML::Load(text)["trajectory"];
  ASSERT_TRUE(t) << text;
  EXPECT_EQ(t["type"].as<std::string>(), "fourier");
  const FourierSeries<double, 3> f = read_series(t);
  ASSERT_TRUE(f.validate().ok());
  EXPECT_DOUBLE_EQ(f.period_s, 8.0);
  // At rest at the start and the end of the period (the coefficients are printed to 10 digits).
  for (const double ts : {0.0, 8.0}) {
    const auto s = f.sample(ts);
    EXPECT_LT((s.q_rad - f.q0_rad).norm(), 1e-8) << ts;
    EXPECT_LT(s.dq_rad_s.norm(), 1e-8) << ts;
    EXPECT_LT(s.ddq_rad_s2.norm(), 1e-8) << ts;
    EXPECT_LT(s.d3q_rad_s3.norm(), 1e-8) << ts;
  }
  // Limits on a fine grid of this test's own.
  const ChainDescription d = load_urdf_chain(kRobots + "/three_joint_arm.urdf");
  const SerialChain<double, 3> chain = make_chain<3>(d);
  double peak_v = 0, peak_effort_use = 0;
  for (int k = 0; k < 1600; ++k) {
    const auto s = f.sample(8.0 * (k + 0.5) / 1600);
    const Vec<double, 3> tau = chain.dynamics<double>(s.q_rad, s.dq_rad_s, s.dq_rad_s, s.ddq_rad_s2, true);
    for (int i = 0; i < 3; ++i) {
      const auto u = static_cast<std::size_t>(i);
      EXPECT_GE(s.q_rad(i), d.position_lower_rad[u]) << k;
      EXPECT_LE(s.q_rad(i), d.position_upper_rad[u]) << k;
      EXPECT_LE(std::fabs(s.dq_rad_s(i)), kVmax * (1 + 1e-6)) << k;
      EXPECT_LE(std::fabs(tau(i)), d.effort_limit_Nm[u]) << k;
      peak_v = std::max(peak_v, std::fabs(s.dq_rad_s(i)));
      peak_effort_use = std::max(peak_effort_use, std::fabs(tau(i)) / d.effort_limit_Nm[u]);
    }
  }
  // It uses the velocity it is allowed (a trajectory at rest would pass the checks above).
  EXPECT_GT(peak_v, 0.5 * kVmax);

  // Pasted into a scenario, it is the trajectory the simulator follows.
  std::string scenario = slurp(std::string(FJ_SOURCE_DIR) + "/host_sim/scenarios/three_joint-move.yaml");
  const std::size_t from = scenario.find("\ntrajectory:"), to = scenario.find("\npath:");
  ASSERT_NE(from, std::string::npos);
  ASSERT_NE(to, std::string::npos);
  scenario = scenario.substr(0, from + 1) + text.substr(text.find("trajectory:")) + scenario.substr(to + 1);
  const Scenario sc = parse_scenario(scenario, std::string(FJ_SOURCE_DIR) + "/host_sim/scenarios/excite.yaml");
  EXPECT_EQ(sc.trajectory.type, "fourier");
  const DesiredTrajectory<float, 3> dt = build_trajectory<float, 3>(sc.trajectory);
  ASSERT_TRUE(dt.validate().ok());
  for (const double ts : {1.3, 4.1, 7.9}) {
    const auto a = dt.sample(RunTime<float>::of_ticks(static_cast<Tick>(ts * 1e3), 1000000));
    const auto b = f.sample(ts);
    EXPECT_LT((a.q_rad.cast<double>() - b.q_rad).norm(), 1e-5) << ts;
  }
  // A malformed fragment is refused by the scenario parser.
  std::string bad = scenario;
  bad.replace(bad.find("  b:"), 4, "  c:");
  EXPECT_THROW(parse_scenario(bad, std::string(FJ_SOURCE_DIR) + "/host_sim/scenarios/excite.yaml"), std::exception);
}

// The paper arm at q0 = 0 with a 15 N m effort limit: gravity alone takes 7.95 N m of joint 1's
// limit (0.53 of it), so a start guess scaled to half the limit's use cannot exist; scaled to half
// the headroom above gravity it does. The trajectory must come out within 15 N m and use it.
TEST(FjExcite, ScalesIntoAnEffortLimitThatGravityAtRestHalfUses) {
  const std::string out = (kDir / "paper.yaml").string();
  constexpr double kEffort_Nm = 15;
  const ToolRun r = run("--robot " + kRobots + "/paper_arm.urdf --period 10 --harmonics 5 --q0-rad 0,0 " +
                        "--max-effort-Nm 15 --evaluations 200 --out " + out);
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(std::isfinite(j.at("condition_number").get<double>()));
  const ChainDescription d = load_urdf_chain(kRobots + "/paper_arm.urdf");
  const SerialChain<double, 2> chain = make_chain<2>(d);
  const YAML::Node t = YAML::Load(slurp(out))["trajectory"];
  ASSERT_TRUE(t);
  FourierSeries<double, 2> f;
  f.period_s = t["period_s"].as<double>();
  f.harmonics = static_cast<int>(t["a"][0].size());
  for (int i = 0; i < 2; ++i) {
    f.q0_rad(i) = t["q0_rad"][i].as<double>();
    for (int l = 0; l < f.harmonics; ++l) {
      f.a_rad_s(i, l) = t["a"][i][l].as<double>();
      f.b_rad_s(i, l) = t["b"][i][l].as<double>();
    }
  }
  ASSERT_TRUE(f.validate().ok());
  const double rest_Nm = std::fabs(chain.gravity(f.q0_rad)(0));
  EXPECT_GT(rest_Nm, 0.5 * kEffort_Nm);  // the case: gravity at rest above half the limit
  double peak_Nm = 0, peak_velocity_use = 0;
  for (int k = 0; k < 2000; ++k) {
    const auto s = f.sample(f.period_s * (k + 0.5) / 2000);
    const Vec<double, 2> tau = chain.dynamics<double>(s.q_rad, s.dq_rad_s, s.dq_rad_s, s.ddq_rad_s2, true);
    peak_Nm = std::max(peak_Nm, tau.cwiseAbs().maxCoeff());
    for (int i = 0; i < 2; ++i)
      peak_velocity_use = std::max(peak_velocity_use, std::fabs(s.dq_rad_s(i)) / d.velocity_limit_rad_s[static_cast<std::size_t>(i)]);
  }
  EXPECT_LE(peak_Nm, kEffort_Nm * (1 + 1e-6));
  EXPECT_GT(peak_Nm, rest_Nm);
  // It moves the arm, not only holds it (measured: 0.70 of the URDF's 3 rad/s, 8.2 N m peak).
  EXPECT_GT(peak_velocity_use, 0.3);
}

TEST(IdentificationRegressor, ConditionNumberIgnoresColumnUnitsAndSeesCollinearity) {
  Eigen::MatrixXd A(4, 2);
  A << 1, 0, 0, 1, 1, 0, 0, 1;  // orthogonal columns
  EXPECT_NEAR(block_condition_number({A}), 1.0, 1e-12);
  Eigen::MatrixXd B = A;
  B.col(1) *= 1e6;  // a parameter in other units: the same number
  EXPECT_NEAR(block_condition_number({A, B}), 1.0, 1e-9);
  Eigen::MatrixXd C(4, 2);
  C << 1, 1, 1, 1.1, 1, 0.9, 1, 1;  // nearly collinear: sqrt((1 + c) / (1 - c)), c the cosine
  const double c = C.col(0).normalized().dot(C.col(1).normalized());
  EXPECT_NEAR(block_condition_number({C}), std::sqrt((1 + c) / (1 - c)), 1e-9);
  EXPECT_FALSE(std::isfinite(block_condition_number({Eigen::MatrixXd::Ones(4, 2)})));
  // Motor rows: the sign column of K, J, Fc, Fv's regressor.
  const Eigen::VectorXd v = (Eigen::VectorXd(3) << -0.5, 0.0, 2.0).finished();
  const Eigen::MatrixXd M = motor_regressor(Eigen::VectorXd::Ones(3), Eigen::VectorXd::Zero(3), v);
  EXPECT_EQ(M.col(2), (Eigen::VectorXd(3) << -1.0, 0.0, 1.0).finished());
  EXPECT_EQ(M.col(3), v);
}

TEST(FjExcite, BadInputExitsTwoWithAMessage) {
  const std::string arm = kRobots + "/three_joint_arm.urdf";
  const std::string out = " --out " + (kDir / "bad.yaml").string();
  ToolRun r = run("--robot /nonexistent/arm.urdf --period 8 --harmonics 4" + out);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;
  r = run("--robot " + arm + " --period -3 --harmonics 4" + out);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--period"), std::string::npos) << r.err;
  r = run("--robot " + arm + " --period nan --harmonics 4" + out);
  EXPECT_EQ(r.rc, 2);
  r = run("--robot " + arm + " --period 8 --harmonics 2" + out);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--harmonics"), std::string::npos) << r.err;
  r = run("--robot " + arm + " --period 8 --harmonics 4 --max-velocity-rad-s 1,2" + out);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("joints"), std::string::npos) << r.err;
  r = run("--robot " + arm + " --period 8 --harmonics 4 --q0-rad 0,-4.5,1" + out);  // below the shoulder's limit
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("shoulder"), std::string::npos) << r.err;
}

}  // namespace excite_test
}  // namespace fj::sim
