// The URDF loader (host_sim/src/robots/urdf_chain.cpp): the shipped arms load, fixed joints
// merge their links' inertia into the moving link above them, and every malformed input gives
// a clear error naming the element (never a crash); fj-dynamics exits 2 on bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fj/robots/lbr_iiwa14.hpp"
#include "fj/robots/three_joint_arm.hpp"
#include "fj/sim/robots/chain_description.hpp"

namespace fj::sim {
namespace {

const std::string kRobots = FJ_ROBOT_DIR;

std::string write_urdf(const std::string& name, const std::string& body) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fj_urdf_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / (name + ".urdf")).string();
  std::ofstream(path) << "<?xml version=\"1.0\"?>\n<robot name=\"" << name << "\">\n" << body << "</robot>\n";
  return path;
}

std::string link(const std::string& name, double mass, const std::string& com = "0 0 0") {
  return "<link name=\"" + name + "\"><inertial><origin xyz=\"" + com + "\"/><mass value=\"" + std::to_string(mass) +
         "\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link>\n";
}
std::string joint(const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, const std::string& xyz = "0 0 0", const std::string& axis = "0 0 1") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/><origin xyz=\"" + xyz + "\"/><axis xyz=\"" + axis +
         "\"/><limit effort=\"10\" velocity=\"1\" lower=\"-1\" upper=\"1\"/></joint>\n";
}

std::string load_error(const std::string& path) {
  try {
    load_urdf_chain(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(UrdfChain, ShippedArmsLoad) {
  const ChainDescription three = load_urdf_chain(kRobots + "/three_joint_arm.urdf");
  EXPECT_EQ(three.dof(), 3);
  const ChainDescription iiwa = load_urdf_chain(kRobots + "/lbr_iiwa14.urdf");
  ASSERT_EQ(iiwa.dof(), 7);
  EXPECT_EQ(iiwa.joint_names.front(), "joint_a1");
  EXPECT_DOUBLE_EQ(iiwa.effort_limit_Nm.front(), 320.0);
  for (const auto& p : iiwa.link_params) EXPECT_GT(p(0), 0.0);
  EXPECT_TRUE(make_chain<7>(iiwa).validate().ok());
}

TEST(UrdfChain, FixedJointsMergeInertiaIntoTheMovingLinkAbove) {
  // link2: 1 kg at (0.2, 0, 0); a tool fixed at (0.3, 0, 0) with 0.5 kg at (0.1, 0, 0) in its frame.
  const std::string path = write_urdf(
      "merge", "<link name=\"base\"/>\n" + link("l1", 2.0) + link("l2", 1.0, "0.2 0 0") + link("tool", 0.5, "0.1 0 0") +
                   joint("j1", "revolute", "base", "l1") + joint("j2", "revolute", "l1", "l2", "0.5 0 0", "0 1 0") +
                   joint("flange", "fixed", "l2", "tool", "0.3 0 0"));
  const ChainDescription d = load_urdf_chain(path);
  ASSERT_EQ(d.dof(), 2);
  const auto& p = d.link_params[1];
  EXPECT_DOUBLE_EQ(p(0), 1.5);
  EXPECT_NEAR(p(1), 1.0 * 0.2 + 0.5 * 0.4, 1e-15);  // h_x
  // Point masses on the x axis: I_yy = I_zz = sum m x^2, the rest zero.
  EXPECT_NEAR(p(7), 1.0 * 0.04 + 0.5 * 0.16, 1e-15);
  EXPECT_NEAR(p(9), 1.0 * 0.04 + 0.5 * 0.16, 1e-15);
  EXPECT_NEAR(p(4), 0.0, 1e-15);
  EXPECT_EQ(d.joints[1].origin_p_m.x(), 0.5);
}

TEST(UrdfChain, MalformedInputGivesAClearError) {
  EXPECT_NE(load_error("/nonexistent/arm.urdf").find("no such file"), std::string::npos);
  {
    const std::filesystem::path p = std::filesystem::temp_directory_path() / "fj_urdf_test" / "garbage.urdf";
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << "<robot name=\"x\"><link name=";
    EXPECT_NE(load_error(p.string()).find("not a valid URDF"), std::string::npos);
  }
  const std::string base = "<link name=\"base\"/>\n";
  EXPECT_NE(load_error(write_urdf("floating", base + link("l1", 1) + joint("j1", "floating", "base", "l1")))
                .find("only revolute, continuous, prismatic and fixed"),
            std::string::npos);
  EXPECT_NE(load_error(write_urdf("branch", base + link("l1", 1) + link("l2", 1) + joint("j1", "revolute", "base", "l1") +
                                                joint("j2", "revolute", "base", "l2")))
                .find("not a serial chain"),
            std::string::npos);
  EXPECT_NE(load_error(write_urdf("massless", base + "<link name=\"l1\"/>\n" + joint("j1", "revolute", "base", "l1")))
                .find("has no mass"),
            std::string::npos);
  EXPECT_NE(load_error(write_urdf("none", base + link("l1", 1) + joint("j1", "fixed", "base", "l1"))).find("no moving joint"),
            std::string::npos);
  std::string eight = base;
  std::string parent = "base";
  for (int i = 1; i <= 8; ++i) {
    // snprintf, not "l" + std::to_string(i): GCC 12 reports a false -Wrestrict on the latter.
    char l[16], j[16];
    std::snprintf(l, sizeof l, "l%d", i);
    std::snprintf(j, sizeof j, "j%d", i);
    eight += link(l, 1) + joint(j, "revolute", parent, l);
    parent = l;
  }
  EXPECT_NE(load_error(write_urdf("eight", eight)).find("more than 7"), std::string::npos);
  // A negative mass.
  EXPECT_NE(load_error(write_urdf("negative", base + link("l1", -1) + joint("j1", "revolute", "base", "l1")))
                .find("l1"),
            std::string::npos);
}

int run(const std::string& args) {
  const int rc = std::system((std::string(FJ_DYNAMICS_BIN) + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(FjDynamics, ExitsTwoOnBadInputAndZeroOnGoodInput) {
  const std::string arm = kRobots + "/three_joint_arm.urdf";
  EXPECT_EQ(run("--robot " + arm + " --q 0.1,0.2,0.3 --dq 0,0,0"), 0);
  EXPECT_EQ(run("--robot " + arm + " --q 0.1,0.2 --dq 0,0,0"), 2);           // wrong length
  EXPECT_EQ(run("--robot " + arm + " --q 0.1,nan,0.3 --dq 0,0,0"), 2);       // not finite
  EXPECT_EQ(run("--robot " + arm + " --q 0.1,0.2,0.3 --dq 0,0,0 --v 1,1,1"), 2);  // --v without --a
  EXPECT_EQ(run("--robot /nonexistent.urdf --q 0 --dq 0"), 2);
}

// Every joint count 1..7: fj-dynamics reads a chain of that many revolute joints when the
// build has the count (FJ_URDF_TOOL_DOFS), and otherwise exits 2 naming the option. Run in a
// build that has them all (host-release), this checks each count; in host-asan (3 and 7), the
// refusal too.
std::string run_stderr(const std::string& args) {
  const std::string err = (std::filesystem::temp_directory_path() / "fj_urdf_test" / "stderr.txt").string();
  const int rc = std::system((std::string(FJ_DYNAMICS_BIN) + " " + args + " >/dev/null 2>" + err).c_str());
  std::ifstream in(err);
  std::stringstream text;
  text << in.rdbuf();
  return std::to_string(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1) + ":" + text.str();
}

TEST(FjDynamics, ReadsEveryBuiltJointCountAndRefusesTheOthersByName) {
  for (int n = 1; n <= 7; ++n) {
    std::string body = link("base", 1.0);
    std::string q, prev = "base";
    for (int i = 1; i <= n; ++i) {
      const std::string l = "l" + std::to_string(i);
      body += link(l, 1.0, "0.1 0 0") + joint("j" + std::to_string(i), "revolute", prev, l, "0.2 0 0", "0 1 0");
      q += (i > 1 ? "," : "") + std::string("0.1");
      prev = l;
    }
    const std::string path = write_urdf("count" + std::to_string(n), body);
    const std::string out = run_stderr("--robot " + path + " --q " + q + " --dq " + q);
    if ((FJ_WITH_CHAIN_DOFS_MASK >> n) & 1) {
      EXPECT_EQ(out, "0:") << n << " joints";
    } else {
      EXPECT_EQ(out.rfind("2:", 0), 0u) << n << " joints: " << out;
      EXPECT_NE(out.find("FJ_URDF_TOOL_DOFS"), std::string::npos) << out;
    }
  }
}

// The committed target headers (firmware/include/fj/robots/) hold exactly the URDFs' numbers,
// and regenerating them with fj-chain-header gives the same bytes.
template <int N>
void expect_same_chain(const SerialChain<double, N>& a, const SerialChain<double, N>& b) {
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_EQ(a.gravity_m_s2, b.gravity_m_s2);
  for (std::size_t i = 0; i < N; ++i) {
    EXPECT_EQ(a.joints[i].kind, b.joints[i].kind);
    EXPECT_EQ(a.joints[i].origin_R, b.joints[i].origin_R);
    EXPECT_EQ(a.joints[i].origin_p_m, b.joints[i].origin_p_m);
    EXPECT_EQ(a.joints[i].axis, b.joints[i].axis);
  }
}

TEST(ChainHeader, CommittedHeadersEqualTheUrdfsBitForBit) {
  expect_same_chain<7>(fj::robots::lbr_iiwa14<double>(), make_chain<7>(load_urdf_chain(kRobots + "/lbr_iiwa14.urdf")));
  expect_same_chain<3>(fj::robots::three_joint_arm<double>(),
                       make_chain<3>(load_urdf_chain(kRobots + "/three_joint_arm.urdf")));
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ChainHeader, RegeneratingGivesTheCommittedBytes) {
  const std::string root = FJ_SOURCE_DIR;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fj_chain_header_test";
  std::filesystem::create_directories(dir);
  for (const char* name : {"lbr_iiwa14", "three_joint_arm"}) {
    const std::string out = (dir / (std::string(name) + ".hpp")).string();
    const std::string cmd = "cd " + root + " && " + FJ_CHAIN_HEADER_BIN + " --robot host_sim/robots/" + name +
                            ".urdf --name " + name + " --out " + out;
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    EXPECT_EQ(slurp(out), slurp(root + "/firmware/include/fj/robots/" + name + ".hpp"))
        << name << ": the committed header is out of date; rerun: " << cmd;
  }
}

}  // namespace
}  // namespace fj::sim
