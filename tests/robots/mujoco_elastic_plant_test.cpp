// An open-loop run of the elastic plant (fj::sim::Plant on the generic serial chain, RK4)
// against MuJoCo's RK4 on the same arm built as MJCF: link hinges as the URDF's bodies, one
// rotor hinge per joint on its own world-fixed body (inertia J about its axis), and a fixed
// tendon L = q_m - q_l with stiffness K per joint (the spring K (q_m - q_l)). Zero motor torque,
// released from a deflected state; both integrators at 1 ms for 1 s. The trajectories agree to
// rounding: the difference is printed and must stay below 1e-9 rad.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <Eigen/Geometry>

#include "fj/sim/plant.hpp"
#include "fj/sim/robots/chain_description.hpp"

namespace fj::sim {
namespace {

const std::string kElasticRobotDir = FJ_ROBOT_DIR;

template <int N>
std::string elastic_mjcf(const SerialChain<double, N>& c, double timestep_s) {
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco model=\"elastic\">\n<compiler angle=\"radian\"/>\n<option timestep=\"" << timestep_s
    << "\" integrator=\"RK4\" gravity=\"" << c.gravity_m_s2.transpose() << "\"/>\n<worldbody>\n";
  for (int i = 0; i < N; ++i) {
    const ChainJoint<double>& j = c.joints[static_cast<std::size_t>(i)];
    const Eigen::Quaterniond qr(j.origin_R);
    const auto p = c.link_params(i);
    const double m = p(0);
    const Eigen::Vector3d com = p.template segment<3>(1) / m;
    Eigen::Matrix3d I_o;
    I_o << p(4), p(5), p(6), p(5), p(7), p(8), p(6), p(8), p(9);
    const Eigen::Matrix3d I_c = I_o - m * (com.squaredNorm() * Eigen::Matrix3d::Identity() - com * com.transpose());
    x << "<body name=\"link" << i << "\" pos=\"" << j.origin_p_m.transpose() << "\" quat=\"" << qr.w() << ' '
      << qr.x() << ' ' << qr.y() << ' ' << qr.z() << "\">\n"
      << "<joint name=\"q" << i << "\" type=\"" << (j.kind == JointKind::kRevolute ? "hinge" : "slide")
      << "\" axis=\"" << j.axis.transpose() << "\"/>\n"
      << "<inertial pos=\"" << com.transpose() << "\" mass=\"" << m << "\" fullinertia=\"" << I_c(0, 0) << ' '
      << I_c(1, 1) << ' ' << I_c(2, 2) << ' ' << I_c(0, 1) << ' ' << I_c(0, 2) << ' ' << I_c(1, 2) << "\"/>\n";
  }
  for (int i = 0; i < N; ++i) x << "</body>\n";
  for (int i = 0; i < N; ++i) {
    x << "<body name=\"rotor" << i << "\" pos=\"" << 5 + i << " 0 0\"><joint name=\"m" << i
      << "\" type=\"hinge\" axis=\"1 0 0\"/><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\""
      << c.motor_inertia_kgm2(i) << " 1 1\"/></body>\n";
  }
  x << "</worldbody>\n<tendon>\n";
  for (int i = 0; i < N; ++i) {
    x << "<fixed name=\"spring" << i << "\" stiffness=\"" << c.stiffness_Nm_per_rad(i)
      << "\" springlength=\"0\"><joint joint=\"m" << i << "\" coef=\"1\"/><joint joint=\"q" << i
      << "\" coef=\"-1\"/></fixed>\n";
  }
  x << "</tendon>\n</mujoco>\n";
  return x.str();
}

template <int N>
void run_open_loop(const std::string& file) {
  SerialChain<double, N> chain = make_chain<N>(load_urdf_chain(kElasticRobotDir + "/" + file));
  for (int i = 0; i < N; ++i) {
    chain.motor_inertia_kgm2(i) = 0.2 + 0.05 * i;  // reflected rotor inertia [kg m^2]
    chain.stiffness_Nm_per_rad(i) = 2000.0 - 150.0 * i;
  }
  const double h = 1e-3;
  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("fj_elastic_" + file + ".xml");
  std::ofstream(path) << elastic_mjcf<N>(chain, h);
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  ASSERT_NE(m, nullptr) << err;
  ASSERT_EQ(m->nv, 2 * N);
  mjData* d = mj_makeData(m);

  Plant<SerialChain<double, N>> plant(chain, PlantOptions<double, N>{});
  PlantState<double, N> x;
  for (int i = 0; i < N; ++i) {
    x.ql_rad(i) = 0.3 * std::sin(1.0 + i);
    x.qm_rad(i) = x.ql_rad(i) + 0.02 * std::cos(2.0 * i);
  }
  // MuJoCo's qpos: links 0..N-1 first (the chain's bodies come first), then the rotors.
  for (int i = 0; i < N; ++i) {
    d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, ("q" + std::to_string(i)).c_str())]] = x.ql_rad(i);
    d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, ("m" + std::to_string(i)).c_str())]] = x.qm_rad(i);
  }
  const Vec<double, N> zero = Vec<double, N>::Zero();
  double worst = 0;
  for (int k = 0; k < 1000; ++k) {
    x = plant.step(x, zero, h);
    mj_step(m, d);
    for (int i = 0; i < N; ++i) {
      const int ql = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, ("q" + std::to_string(i)).c_str())];
      const int qm = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, ("m" + std::to_string(i)).c_str())];
      worst = std::max({worst, std::abs(d->qpos[ql] - x.ql_rad(i)), std::abs(d->qpos[qm] - x.qm_rad(i))});
    }
  }
  std::printf("%s: elastic open loop, 1000 RK4 steps of 1 ms, max |q - q_MuJoCo| = %.2e rad\n", file.c_str(), worst);
  EXPECT_LT(worst, 1e-9);
  EXPECT_TRUE(x.finite());
  mj_deleteData(d);
  mj_deleteModel(m);
}

TEST(MujocoElasticPlant, ThreeJointArmOpenLoopMatchesMujoco) { run_open_loop<3>("three_joint_arm.urdf"); }
TEST(MujocoElasticPlant, SevenJointIiwaOpenLoopMatchesMujoco) { run_open_loop<7>("lbr_iiwa14.urdf"); }

}  // namespace
}  // namespace fj::sim
