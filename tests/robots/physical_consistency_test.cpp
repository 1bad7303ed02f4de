// Physical consistency on input (host_sim/include/fj/sim/robots/physical_consistency.hpp): the
// URDF loader refuses a link whose inertial no mass distribution could have, naming the link and
// the condition; --allow-inconsistent loads it with a warning; the shipped arms pass; a joint
// whose parent is its own child is refused.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fj/sim/robots/chain_description.hpp"
#include "fj/sim/robots/physical_consistency.hpp"

namespace fj::sim {
namespace consistency_test {

const std::string kRobots = FJ_ROBOT_DIR;

std::string write_urdf(const std::string& name, const std::string& body) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fj_consistency_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / (name + ".urdf")).string();
  std::ofstream(path) << "<?xml version=\"1.0\"?>\n<robot name=\"" << name << "\">\n" << body << "</robot>\n";
  return path;
}

// base -> j1 (revolute) -> l1 -> j2 (revolute) -> l2, l2's inertial given.
std::string arm(const std::string& l2_mass, const std::string& l2_inertia) {
  return "<link name=\"base\"/>\n"
         "<link name=\"l1\"><inertial><mass value=\"1\"/>"
         "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n"
         "<link name=\"l2\"><inertial><origin xyz=\"0.1 0 0\"/><mass value=\"" +
         l2_mass + "\"/><inertia " + l2_inertia +
         "/></inertial></link>\n"
         "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"l1\"/>"
         "<axis xyz=\"0 0 1\"/><limit effort=\"10\" velocity=\"1\" lower=\"-1\" upper=\"1\"/></joint>\n"
         "<joint name=\"j2\" type=\"revolute\"><parent link=\"l1\"/><child link=\"l2\"/><origin xyz=\"0.3 0 0\"/>"
         "<axis xyz=\"0 1 0\"/><limit effort=\"10\" velocity=\"1\" lower=\"-1\" upper=\"1\"/></joint>\n";
}

std::string load_error(const std::string& path) {
  try {
    load_urdf_chain(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(PhysicalConsistency, TheShippedArmsPass) {
  for (const char* f : {"three_joint_arm.urdf", "lbr_iiwa14.urdf"}) {
    const ChainDescription d = load_urdf_chain(kRobots + "/" + f);
    EXPECT_TRUE(d.warnings.empty()) << f;
    // The merged moving bodies too, as an identified model would be checked.
    Eigen::VectorXd theta(10 * d.dof());
    for (int i = 0; i < d.dof(); ++i) theta.segment<10>(10 * i) = d.link_params[static_cast<std::size_t>(i)];
    EXPECT_TRUE(chain_violations(theta, d.link_names).empty()) << f;
    for (int i = 0; i < d.dof(); ++i)
      EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(pseudo_inertia(d.link_params[static_cast<std::size_t>(i)]))
                    .eigenvalues()(0),
                0.0)
          << f << " link " << i;
  }
}

TEST(PhysicalConsistency, TheLoaderRefusesAnInconsistentLinkByNameAndCondition) {
  const std::string negative =
      load_error(write_urdf("neg_ixx", arm("1", "ixx=\"-0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.2\"")));
  EXPECT_NE(negative.find("link 'l2'"), std::string::npos) << negative;
  EXPECT_NE(negative.find("not positive semidefinite"), std::string::npos) << negative;
  EXPECT_NE(negative.find("--allow-inconsistent"), std::string::npos) << negative;

  const std::string triangle =
      load_error(write_urdf("triangle", arm("1", "ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.5\"")));
  EXPECT_NE(triangle.find("link 'l2'"), std::string::npos) << triangle;
  EXPECT_NE(triangle.find("triangle inequality"), std::string::npos) << triangle;

  // Off-diagonal terms: diagonal 0.1 each, ixy 0.15 gives principal moments -0.05, 0.1, 0.25.
  const std::string offdiag =
      load_error(write_urdf("offdiag", arm("1", "ixx=\"0.1\" ixy=\"0.15\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"")));
  EXPECT_NE(offdiag.find("not positive semidefinite"), std::string::npos) << offdiag;

  const std::string mass =
      load_error(write_urdf("neg_mass", arm("-2", "ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"")));
  EXPECT_NE(mass.find("link 'l2'"), std::string::npos) << mass;
  EXPECT_NE(mass.find("negative"), std::string::npos) << mass;

  const std::string massless =
      load_error(write_urdf("zero_mass", arm("0", "ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"")));
  EXPECT_NE(massless.find("mass is 0 but the inertia is not"), std::string::npos) << massless;
}

TEST(PhysicalConsistency, RoundOffWithinTheToleranceIsAccepted) {
  // A thin rod along x (ixx = 0, iyy = izz) with izz printed 6 significant digits too high
  // misses the triangle inequality by 5e-6 of its value: accepted. 2e-4 of the trace is not.
  EXPECT_EQ(load_error(write_urdf("rod", arm("1", "ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0.0833333\" iyz=\"0\" "
                                                  "izz=\"0.0833337\""))),
            "");
  EXPECT_NE(load_error(write_urdf("rod_off", arm("1", "ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0.0833333\" iyz=\"0\" "
                                                      "izz=\"0.0833833\"")))
                .find("triangle inequality"),
            std::string::npos);
  // A point mass (zero inertia about its centre) is consistent.
  EXPECT_EQ(load_error(write_urdf("point", arm("1", "ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\""))), "");
}

TEST(PhysicalConsistency, AllowInconsistentLoadsWithAWarningPerLink) {
  const std::string path =
      write_urdf("allowed", arm("1", "ixx=\"-0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.2\""));
  const ChainDescription d = load_urdf_chain(path, {.allow_inconsistent = true});
  ASSERT_EQ(d.dof(), 2);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_NE(d.warnings[0].find("link 'l2'"), std::string::npos) << d.warnings[0];
  // The merged parameters of the loaded body fail the same check (what fj-identify checks).
  const auto v = body_params_violation(d.link_params[1]);
  ASSERT_TRUE(v.has_value());
  EXPECT_NE(v->find("not positive semidefinite"), std::string::npos) << *v;
}

TEST(PhysicalConsistency, TheBodyParameterCheckIsThePseudoInertiaCondition) {
  // For random bodies, consistent (within tolerance) iff the pseudo-inertia's smallest
  // eigenvalue is >= 0 (away from the boundary).
  std::srand(3);
  auto uni = [] { return 2.0 * std::rand() / RAND_MAX - 1.0; };
  int consistent = 0, inconsistent = 0;
  for (int k = 0; k < 400; ++k) {
    Vec<double, 10> p;
    p(0) = 0.5 + std::fabs(uni());
    p.segment<3>(1) = p(0) * 0.2 * Eigen::Vector3d(uni(), uni(), uni());
    for (int i = 4; i < 10; ++i) p(i) = 0.06 * uni();
    p(4) += 0.12;
    p(7) += 0.12;
    p(9) += 0.12;
    const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(pseudo_inertia(p)).eigenvalues()(0);
    if (std::fabs(lmin) < 1e-3) continue;
    const bool ok = !body_params_violation(p).has_value();
    EXPECT_EQ(ok, lmin > 0.0) << k << " lmin " << lmin;
    (ok ? consistent : inconsistent)++;
  }
  EXPECT_GT(consistent, 20);
  EXPECT_GT(inconsistent, 20);
}

TEST(UrdfChain, AJointWhoseParentIsItsChildIsRefused) {
  const std::string path = write_urdf(
      "self", "<link name=\"base\"/>\n<link name=\"l1\"><inertial><mass value=\"1\"/>"
              "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n"
              "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"l1\"/><axis xyz=\"0 0 1\"/>"
              "<limit effort=\"1\" velocity=\"1\" lower=\"-1\" upper=\"1\"/></joint>\n"
              "<joint name=\"jself\" type=\"revolute\"><parent link=\"l1\"/><child link=\"l1\"/><axis xyz=\"0 0 1\"/>"
              "<limit effort=\"1\" velocity=\"1\" lower=\"-1\" upper=\"1\"/></joint>\n");
  const std::string e = load_error(path);
  EXPECT_TRUE(e.find("jself") != std::string::npos || e.find("not a valid URDF") != std::string::npos) << e;
  EXPECT_NE(e.find("same link"), std::string::npos) << e;
}

int run_dynamics(const std::string& args, std::string* err) {
  const std::string err_path = (std::filesystem::temp_directory_path() / "fj_consistency_test" / "stderr.txt").string();
  const int rc = std::system((std::string(FJ_DYNAMICS_BIN) + " " + args + " >/dev/null 2>" + err_path).c_str());
  std::ifstream in(err_path);
  std::stringstream text;
  text << in.rdbuf();
  *err = text.str();
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(FjDynamics, RefusesAnInconsistentUrdfUnlessAllowedThenWarns) {
  // The shipped 3-joint arm with link_2's ixx negative: every build's fj-dynamics reads 3 joints
  // (host-asan's only 3 and 7).
  std::ifstream in(kRobots + "/three_joint_arm.urdf");
  std::stringstream text;
  text << in.rdbuf();
  std::string urdf = text.str();
  const std::string good = "ixx=\"0.13\"";
  ASSERT_NE(urdf.find(good), std::string::npos);
  urdf.replace(urdf.find(good), good.size(), "ixx=\"-0.1\"");
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fj_consistency_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "cli_neg.urdf").string();
  std::ofstream(path) << urdf;
  std::string err;
  EXPECT_EQ(run_dynamics("--robot " + path + " --q 0,0,0 --dq 0,0,0", &err), 2);
  EXPECT_NE(err.find("link 'link_2'"), std::string::npos) << err;
  EXPECT_EQ(run_dynamics("--robot " + path + " --q 0,0,0 --dq 0,0,0 --allow-inconsistent", &err), 0) << err;
  EXPECT_NE(err.find("warning"), std::string::npos) << err;
  EXPECT_NE(err.find("link 'link_2'"), std::string::npos) << err;
}

}  // namespace consistency_test
}  // namespace fj::sim
