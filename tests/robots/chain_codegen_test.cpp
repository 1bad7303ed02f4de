// fj-chain-codegen (fj/sim/robots/chain_codegen.hpp): the generated closed-form M(q), C(q, q') q',
// g(q) and C q' + g against SerialChain's recursive algorithms, to 1e-12 relative (in norm) at
// seeded random states; M positive definite there; the committed headers are what the tool
// writes today. The 3-joint arm's header is compiled here; the 7-joint arm's in
// chain_codegen_iiwa_test.cpp. Both in the closed_loop tier (tests/robots/CMakeLists.txt).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "chain_codegen_check.hpp"
#include "fj/robots/three_joint_arm.hpp"
#include "fj/robots/three_joint_arm_closed_form.hpp"
#include "fj/sim/robots/chain_codegen.hpp"

namespace fj::sim {
namespace {

TEST(ChainCodegen, ThreeJointArmEqualsSerialChain) {
  test::expect_closed_form_equals_chain<robots::three_joint_arm_closed_form>(robots::three_joint_arm<double>(), 200);
}

// A seeded random chain with revolute joints about skew axes and a prismatic joint, through the
// graph interpreter (no compile): the recording itself against SerialChain.
SerialChain<double, 4> random_chain(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SerialChain<double, 4> c;
  for (int i = 0; i < 4; ++i) {
    ChainJoint<double>& j = c.joints[static_cast<std::size_t>(i)];
    j.kind = i == 2 ? JointKind::kPrismatic : JointKind::kRevolute;
    j.origin_R = Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    j.origin_p_m = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.3;
    j.axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    const Eigen::Vector3d d(0.05 + 0.05 * (1.0 + u(rng)), 0.05 + 0.05 * (1.0 + u(rng)), 0.05 + 0.05 * (1.0 + u(rng)));
    c.set_link_inertial(i, 1.5 + u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.2, R * d.asDiagonal() * R.transpose());
  }
  c.gravity_m_s2 = Eigen::Vector3d(0.5, -1.0, -9.81);
  return c;
}

double relative_gap(const std::vector<double>& got, const Eigen::VectorXd& want) {
  const Eigen::VectorXd g = Eigen::Map<const Eigen::VectorXd>(got.data(), static_cast<Eigen::Index>(got.size()));
  return (g - want).norm() / want.norm();
}

TEST(ChainCodegen, RecordedGraphOfARandomChainWithAPrismaticJointEqualsSerialChain) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 5; ++trial) {
    const SerialChain<double, 4> c = random_chain(rng);
    const codegen::ChainPrograms p = codegen::record(c);
    for (int k = 0; k < 20; ++k) {
      const Vec<double, 4> q(u(rng), u(rng), u(rng), u(rng)), dq(u(rng), u(rng), u(rng), u(rng));
      const codegen::Evaluated e =
          codegen::evaluate(p, std::vector<double>(q.data(), q.data() + 4), std::vector<double>(dq.data(), dq.data() + 4));
      const SquareMat<double, 4> m = c.inertia(q);
      const Vec<double, 4> g = c.gravity(q);
      EXPECT_LT(relative_gap(e.inertia, m.transpose().reshaped()), 1e-12) << trial;  // row-major
      EXPECT_LT(relative_gap(e.coriolis_dq, c.bias(q, dq) - g), 1e-12) << trial;
      EXPECT_LT(relative_gap(e.gravity, g), 1e-12) << trial;
      EXPECT_LT(relative_gap(e.bias, c.bias(q, dq)), 1e-12) << trial;
    }
  }
}

// Pruning: joint 0 of the 3-joint arm turns about the base's gravity axis, so g(q) has no
// sin/cos of q(0) (the folded rotation leaves gravity's z component a constant); its M(q) does
// not depend on q(0) either.
std::string function_text(const std::string& header, const std::string& signature) {
  const std::size_t begin = header.find(signature);
  return begin == std::string::npos ? std::string() : header.substr(begin, header.find("return", begin) - begin);
}

TEST(ChainCodegen, AngleAboutTheGravityAxisIsPrunedFromMAndG) {
  const std::string h = codegen::emit_header(codegen::record(robots::three_joint_arm<double>()), "arm", "");
  const std::string g = function_text(h, "gravity(const Vec<T, 3>& q)");
  const std::string m = function_text(h, "inertia(const Vec<T, 3>& q)");
  const std::string c = function_text(h, "coriolis_dq(const Vec<T, 3>& q");
  ASSERT_FALSE(g.empty());
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(g.find("sin_cos(q(0))"), std::string::npos) << g;
  EXPECT_EQ(m.find("sin_cos(q(0))"), std::string::npos);
  EXPECT_NE(g.find("sin_cos(q(1))"), std::string::npos);
  EXPECT_NE(c.find("dq(0)"), std::string::npos);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ChainCodegen, RegeneratingGivesTheCommittedBytes) {
  const std::string root = FJ_SOURCE_DIR;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fj_chain_codegen_test";
  std::filesystem::create_directories(dir);
  for (const char* robot : {"lbr_iiwa14", "three_joint_arm"}) {
    const std::string name = std::string(robot) + "_closed_form";
    const std::string out = (dir / (name + ".hpp")).string();
    const std::string cmd = "cd " + root + " && " + FJ_CHAIN_CODEGEN_BIN + " --robot host_sim/robots/" + robot +
                            ".urdf --name " + name + " --out " + out;
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    EXPECT_EQ(slurp(out), slurp(root + "/firmware/include/fj/robots/" + name + ".hpp"))
        << name << ": the committed header is out of date; rerun: " << cmd;
  }
}

TEST(ChainCodegen, BadArgumentsExitTwoWithAMessage) {
  const std::string root = FJ_SOURCE_DIR;
  const std::string out = (std::filesystem::temp_directory_path() / "fj_chain_codegen_bad.hpp").string();
  for (const std::string& args : {"--robot /nonexistent.urdf --name x --out " + out,
                                 "--robot " + root + "/host_sim/robots/three_joint_arm.urdf --name 3x --out " + out,
                                 std::string("--robot")}) {
    const std::string cmd = std::string(FJ_CHAIN_CODEGEN_BIN) + " " + args + " 2>/dev/null";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << cmd;
    EXPECT_EQ(WEXITSTATUS(status), 2) << cmd;
  }
}

}  // namespace
}  // namespace fj::sim
