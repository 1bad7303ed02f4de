// fj-identify-proof: the closed-loop identification proof at full size (make bench,
// tools/bench/identify_proof.sh; docs/identification.md). Two steps around fj-identify:
//
//   fj-identify-proof excite --template T.yaml --trajectory EXCITE.yaml --out DIR
//       [--truth-urdf ARM.urdf] [--exact-positions]
//     T with EXCITE's trajectory (fj-excite's output) is DIR/excite.yaml. It runs (fj-sim's
//     library), and DIR/log.csv gets t, ql_i, qm_i, tau_i as the hardware reads them: link angles
//     in link-encoder counts, motor angles in motor-encoder counts through the gear, the torque
//     in the CiA 402 drive's thousandths of its rated torque, what the drive applies
//     (--exact-positions: the angles exact, the torque still as applied). DIR/prior.urdf
//     is the user's CAD guess: the truth with every link's ten parameters times the controller's
//     factor for that joint (T's model_scale; the paper arm: 1.3 and 0.7).
//   fj-identify --robot DIR/prior.urdf --log DIR/log.csv --out DIR/id --torque-delay-s ...
//   fj-identify-proof check --scenario DIR/excite.yaml --identified DIR/id --log DIR/log.csv
//       --validation V.yaml --torque-delay-s S [--truth-urdf ARM.urdf] --out DIR/proof.json
//     Identifies again in-process with fj-identify's options (and checks that it agrees with
//     DIR/id/model.json), then: each parameter against the truth; the rigid-body torque of
//     DIR/id/robot.urdf against the truth's on V's trajectory (which the excitation never ran);
//     V tracked on the excitation's hardware and plant with the exact model, the 30 % error and
//     the identified model: what a user has from fj-identify (model.json's K and J, the user's
//     guess where it reports a parameter not identified, robot.urdf's link inertials, the
//     identified friction as the feed-forward), or with --regression-model the regression's own
//     values everywhere. Prints a markdown table; DIR/proof.json has every number.
//
// --truth-urdf: the arm as a URDF when the scenario's model is not a serial chain (the paper's
// arm, host_sim/robots/paper_arm.urdf; check verifies that its five dynamic parameters are the
// scenario model's). Exit status: 0, or 2 with a message on bad input.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "fj/sim/identify/consistent_fit.hpp"
#include "fj/sim/identify/identify.hpp"
#include "fj/sim/identify/log.hpp"
#include "fj/sim/identify/output.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/serial_chains.hpp"

namespace {

namespace fs = std::filesystem;
namespace id = fj::sim::identify;
using fj::sim::ChainDescription;
using fj::sim::Scenario;
using fj::sim::TraceTable;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ChainDescription truth_chain(const Scenario& sc, const std::string& truth_urdf) {
  if (sc.model.type == "serial_chain") return fj::sim::load_urdf_chain(sc.model.urdf);
  if (truth_urdf.empty())
    throw std::runtime_error("the scenario's model is " + sc.model.type + ": give its URDF with --truth-urdf");
  return fj::sim::load_urdf_chain(truth_urdf);
}

// The paper arm's a1..a5 (fj/model/two_link_planar_arm.hpp) of a two-joint chain whose joints turn
// about -y, links along x (paper_arm.urdf): link params about each joint's origin.
std::vector<double> planar_params(const ChainDescription& c, double g) {
  const auto& p1 = c.link_params[0];
  const auto& p2 = c.link_params[1];
  const double l1 = c.joints[1].origin_p_m(0);
  const double m2 = p2(0), h1 = p1(1), h2 = p2(1), I1 = p1(7), I2 = p2(7);
  return {I1 + m2 * l1 * l1 + I2, l1 * h2, I2, (h1 + m2 * l1) * g, h2 * g};
}

std::vector<double> model_planar_params(const Scenario& sc) {
  const auto& L = sc.model.links;
  const double m1 = L[0].mass_kg, l1 = L[0].length_m, m2 = L[1].mass_kg, l2 = L[1].length_m, g = sc.model.gravity_m_s2;
  const double lc1 = l1 / 2, lc2 = l2 / 2, I1 = m1 * l1 * l1 / 12, I2 = m2 * l2 * l2 / 12;
  return {m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2) + I1 + I2, m2 * l1 * lc2, m2 * lc2 * lc2 + I2,
          (m1 * lc1 + m2 * l1) * g, m2 * lc2 * g};
}

// The controller's factor on joint i's link (the prior's): theta_scale of the link's first
// parameter for a serial chain; 1.3 / 0.7 alternately for the paper arm.
double prior_factor(const Scenario& sc, int i) {
  const auto& ts = sc.controller.theta_scale;
  if (sc.model.type == "serial_chain" && !ts.empty()) return ts[static_cast<std::size_t>(10 * i)];
  return i % 2 == 0 ? 1.3 : 0.7;
}

// ---- excite ------------------------------------------------------------------------------

std::string log_csv(const Scenario& sc, const TraceTable& tr, bool quantise) {
  const int n = sc.model.dof();
  const double two_pi = 2 * M_PI;
  std::ostringstream s;
  s.precision(17);
  s << "t";
  for (const char* b : {"ql_", "qm_", "tau_"})
    for (int i = 1; i <= n; ++i) s << "," << b << i;
  s << "\n";
  const auto& hw = sc.hardware;
  auto gear = [&](int i) { return hw.gear_ratio.empty() ? 100.0 : hw.gear_ratio[static_cast<std::size_t>(i)]; };
  auto link_cpr = [&](int i) {
    return hw.link_encoder_counts_per_rev.empty() ? 1048576.0 : hw.link_encoder_counts_per_rev[static_cast<std::size_t>(i)];
  };
  auto q = [&](double v, double step) { return quantise ? std::round(v / step) * step : v; };  // positions
  for (std::size_t r = 0; r < tr.rows(); ++r) {
    s << tr.at(r, tr.column("t"));
    for (int i = 0; i < n; ++i) s << "," << q(tr.at(r, tr.column("ql_" + std::to_string(i + 1))), two_pi / link_cpr(i));
    for (int i = 0; i < n; ++i)
      s << "," << q(tr.at(r, tr.column("qm_" + std::to_string(i + 1))), two_pi / (hw.cia402_counts_per_rev * gear(i)));
    // The drive's unit: a thousandth of the rated (motor-side) torque, times the gear at the joint.
    // Always: the torque the drive applies, the command rounded to the drive's unit (what its
    // RPDO carries and a candump shows).
    for (int i = 0; i < n; ++i) {
      const double step = gear(i) * hw.cia402_rated_torque_mNm * 1e-6;
      s << "," << std::round(tr.at(r, tr.column("tau_" + std::to_string(i + 1))) / step) * step;
    }
    s << "\n";
  }
  return s.str();
}

int excite(const std::string& templ, const std::string& trajectory, const std::string& truth_urdf,
           const std::string& out, bool no_quantise) {
  YAML::Node t = YAML::LoadFile(templ);
  const YAML::Node traj = YAML::LoadFile(trajectory);
  if (!traj["trajectory"]) throw std::runtime_error(trajectory + ": no trajectory section");
  t["trajectory"] = traj["trajectory"];
  fs::create_directories(out);
  const std::string path = (fs::path(out) / "excite.yaml").string();
  {
    std::ofstream f(path);
    f << "# " << templ << " with the trajectory of " << trajectory << "\n" << YAML::Dump(t) << "\n";
  }
  // The template's relative URDF resolves beside the template, as fj-sim would resolve it.
  const Scenario sc = fj::sim::parse_scenario(read_text(path), templ);
  if (sc.hardware.drive_protocol != "cia402") throw std::runtime_error(templ + ": the proof needs CiA 402 drives");
  const fj::sim::RunResult run = fj::sim::simulate(sc);
  if (run.summary.value("diverged", true)) throw std::runtime_error("the excitation diverged: " + run.summary.dump());
  std::ofstream(fs::path(out) / "log.csv") << log_csv(sc, run.trace, no_quantise == false);
  const ChainDescription truth = truth_chain(sc, truth_urdf);
  id::ConsistentFit prior;
  for (int i = 0; i < truth.dof(); ++i)
    prior.link_params.push_back(truth.link_params[static_cast<std::size_t>(i)] * prior_factor(sc, i));
  const std::string truth_path = sc.model.type == "serial_chain" ? sc.model.urdf : truth_urdf;
  id::write_consistent_urdf(truth_path, truth, prior, (fs::path(out) / "prior.urdf").string());
  std::ofstream(fs::path(out) / "excite_summary.json") << run.summary.dump(2) << "\n";
  std::printf("fj-identify-proof: %s: %zu samples to %s/log.csv (%s), prior %s/prior.urdf\n", sc.name.c_str(),
              run.trace.rows(), out.c_str(), no_quantise ? "exact angles, torque as applied" : "as the encoders and the drives count", out.c_str());
  return 0;
}

// ---- check -------------------------------------------------------------------------------

// Base parameters `pi` (those of the identified URDF) as factors on the truth's link parameters: the smallest change
// (in each link's mass and radius-of-gyration scales) that gives them, moving only parameters
// not zero in the truth (a factor cannot move a zero). `miss_std`: the largest remaining
// difference from the estimate, in its std.
std::vector<double> theta_scale_for(const ChainDescription& truth, const id::IdentifyResult& r,
                                    const Eigen::VectorXd& pi, double& miss_std) {
  const int n = truth.dof(), P = 10 * n, nb = r.base.count();
  Eigen::VectorXd theta(P), scale(P);
  for (int i = 0; i < n; ++i) {
    const auto& p = truth.link_params[static_cast<std::size_t>(i)];
    theta.segment<10>(10 * i) = p;
    const double rho2 = (p(4) + p(7) + p(9)) / (2 * p(0));
    scale(10 * i) = p(0);
    scale.segment<3>(10 * i + 1).setConstant(p(0) * std::sqrt(rho2));
    scale.segment<6>(10 * i + 4).setConstant(p(0) * rho2);
  }
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nb, P);
  for (int j = 0; j < nb; ++j) {
    B(j, r.base.independent[static_cast<std::size_t>(j)]) = 1;
    for (std::size_t l = 0; l < r.base.dependent.size(); ++l)
      B(j, r.base.dependent[l]) = r.base.beta(j, static_cast<Eigen::Index>(l));
  }
  for (int c = 0; c < P; ++c)
    if (theta(c) == 0.0) B.col(c).setZero();
  const Eigen::VectorXd z = (B * scale.asDiagonal()).completeOrthogonalDecomposition().solve(pi - B * theta);
  const Eigen::VectorXd miss = B * scale.asDiagonal() * z - (pi - B * theta);
  miss_std = 0;
  for (int j = 0; j < nb; ++j)
    miss_std = std::max(miss_std, std::abs(miss(j)) / r.base_parameters[static_cast<std::size_t>(j)].std);
  std::vector<double> f(static_cast<std::size_t>(P), 1.0);
  for (int c = 0; c < P; ++c)
    if (theta(c) != 0.0) f[static_cast<std::size_t>(c)] = 1.0 + scale(c) * z(c) / theta(c);
  return f;
}

// Per joint rms of e_l over the run's last `window_s`.
std::vector<double> rms_last(const TraceTable& tr, int n, double window_s) {
  const double t_end = tr.at(tr.rows() - 1, tr.column("t"));
  std::vector<double> out;
  for (int i = 1; i <= n; ++i) {
    double s = 0;
    std::size_t k = 0;
    for (std::size_t r = 0; r < tr.rows(); ++r) {
      if (tr.at(r, tr.column("t")) < t_end - window_s + 1e-9) continue;
      s += std::pow(tr.at(r, tr.column("el_" + std::to_string(i))), 2);
      ++k;
    }
    out.push_back(std::sqrt(s / double(k)));
  }
  return out;
}

fj::sim::RunResult run_checked(const Scenario& sc, const std::string& what) {
  fj::sim::RunResult r = fj::sim::simulate(sc);
  if (r.summary.value("diverged", true))
    std::fprintf(stderr, "fj-identify-proof: %s diverged: %s\n", what.c_str(), r.summary.value("diverged_reason", std::string("?")).c_str());
  return r;
}

double value_or(const id::Estimate& e, double fallback) { return e.identified ? e.value : fallback; }

int check(const std::string& scenario_path, const std::string& identified_dir, const std::string& log_path,
          const std::string& validation_path, const std::string& truth_urdf, double torque_delay_s,
          bool link_friction, bool regression, const std::string& out_path) {
  const Scenario sc = fj::sim::load_scenario(scenario_path);
  const int n = sc.model.dof();
  const ChainDescription truth = truth_chain(sc, truth_urdf);
  if (truth.dof() != n) throw std::runtime_error("the truth URDF has " + std::to_string(truth.dof()) + " joints, the scenario " + std::to_string(n));
  nlohmann::json j;
  j["scenario"] = sc.name;
  if (sc.model.type == "two_link_planar_arm") {
    // The URDF is the scenario's arm: its five dynamic parameters agree.
    const std::vector<double> a = planar_params(truth, sc.model.gravity_m_s2), m = model_planar_params(sc);
    double worst = 0;
    for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] / m[k] - 1));
    j["truth_urdf_vs_model_max_rel"] = worst;
    if (worst > 1e-6) throw std::runtime_error(truth_urdf + " is not the scenario's arm (parameter off by " + std::to_string(worst) + ")");
  }

  // Identify as fj-identify did (same log, options, prior), and check it agrees.
  id::IdentifyOptions o;
  o.torque_delay_s = torque_delay_s;
  o.link_friction = link_friction;
  const ChainDescription prior = fj::sim::load_urdf_chain((fs::path(identified_dir) / "../prior.urdf").lexically_normal().string());
  const id::IdentifyResult r = id::identify(prior, id::read_log_csv(log_path, n), o);
  const nlohmann::json model = nlohmann::json::parse(read_text((fs::path(identified_dir) / "model.json").string()));
  for (int i = 0; i < n; ++i) {
    const auto& k = model["stiffness_Nm_per_rad"][static_cast<std::size_t>(i)];
    const double v = r.stiffness_Nm_per_rad[static_cast<std::size_t>(i)].value;
    if (!k.is_null() && std::abs(k.get<double>() / v - 1) > 1e-9)
      throw std::runtime_error("model.json's K of joint " + std::to_string(i + 1) + " is not this log's (run fj-identify with the same --torque-delay-s)");
  }

  // Each parameter against the truth.
  std::vector<double> Fc(static_cast<std::size_t>(n), 0.0), Fv(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) {
    if (!sc.plant.motor_coulomb_Nm.empty()) Fc[static_cast<std::size_t>(i)] = sc.plant.motor_coulomb_Nm[static_cast<std::size_t>(i)];
    if (!sc.plant.motor_viscous_Nms_per_rad.empty()) Fv[static_cast<std::size_t>(i)] = sc.plant.motor_viscous_Nms_per_rad[static_cast<std::size_t>(i)];
  }
  auto param = [&](const std::vector<id::Estimate>& e, const std::vector<double>& t) {
    nlohmann::json a = nlohmann::json::array();
    for (int i = 0; i < n; ++i) {
      const id::Estimate& x = e[static_cast<std::size_t>(i)];
      const double tv = t[static_cast<std::size_t>(i)];
      nlohmann::json row = {{"truth", tv}, {"identified", x.identified}};
      if (x.identified) {
        row["value"] = x.value;
        row["std"] = x.std;
        row["error_percent"] = 100 * (x.value / tv - 1);
        row["error_std"] = (x.value - tv) / x.std;
      } else {
        row["reason"] = x.reason;
      }
      a.push_back(row);
    }
    return a;
  };
  j["stiffness_Nm_per_rad"] = param(r.stiffness_Nm_per_rad, sc.model.stiffness_Nm_per_rad);
  j["motor_inertia_kgm2"] = param(r.motor_inertia_kgm2, sc.model.motor_inertia_kgm2);
  j["motor_coulomb_friction_Nm"] = param(r.motor_coulomb_friction_Nm, Fc);
  j["motor_viscous_friction_Nms_per_rad"] = param(r.motor_viscous_friction_Nms_per_rad, Fv);
  if (link_friction) {
    std::vector<double> Fvl(static_cast<std::size_t>(n), 0.0);
    if (!sc.plant.link_viscous_Nms_per_rad.empty()) Fvl = sc.plant.link_viscous_Nms_per_rad;
    j["link_viscous_friction_Nms_per_rad"] = param(r.link_viscous_friction_Nms_per_rad, Fvl);
    j["link_coulomb_friction_Nm"] = param(r.link_coulomb_friction_Nm, std::vector<double>(static_cast<std::size_t>(n), 0.0));
  }
  j["deflection_rms_counts"] = std::vector<double>(r.deflection_rms_counts.data(), r.deflection_rms_counts.data() + n);
  j["condition_number"] = r.condition_number;
  {
    Eigen::VectorXd theta(10 * n);
    for (int i = 0; i < n; ++i) theta.segment<10>(10 * i) = truth.link_params[static_cast<std::size_t>(i)];
    const Eigen::VectorXd pt = r.base.base_theta(theta);
    double worst = 0;
    int identified = 0;
    for (int b = 0; b < r.base.count(); ++b) {
      const id::Estimate& e = r.base_parameters[static_cast<std::size_t>(b)];
      if (!e.identified) continue;
      ++identified;
      worst = std::max(worst, std::abs(e.value - pt(b)) / e.std);
    }
    j["base_parameters"] = {{"count", r.base.count()}, {"identified", identified}, {"max_error_std", worst}};
  }

  // The validation trajectory on the excitation's hardware and plant.
  Scenario v = fj::sim::load_scenario(validation_path);
  v.path = sc.path;
  v.hardware = sc.hardware;
  v.plant = sc.plant;
  v.controller.friction_compensation = {};
  v.controller.friction_compensation.enabled = true;
  v.controller.friction_compensation.motor_coulomb_Nm = Fc;
  v.controller.friction_compensation.motor_viscous_Nms_per_rad = Fv;
  v.controller.theta_scale.clear();
  v.controller.K_scale.clear();
  v.controller.J_scale.clear();
  const fj::sim::RunResult exact_run = run_checked(v, "the validation with the exact model");
  const TraceTable& tr = exact_run.trace;

  // Rigid-body torque of the identified URDF against the truth's, on the validation's states.
  {
    const ChainDescription ident = fj::sim::load_urdf_chain((fs::path(identified_dir) / "robot.urdf").string());
    const Eigen::Index rows = static_cast<Eigen::Index>(tr.rows()) - 2;
    Eigen::MatrixXd q(rows, n), dq(rows, n), ddq(rows, n);
    const double dt = tr.at(1, 0) - tr.at(0, 0);
    for (Eigen::Index k = 0; k < rows; ++k)
      for (int i = 0; i < n; ++i) {
        const std::size_t row = static_cast<std::size_t>(k + 1);
        const std::string s = std::to_string(i + 1);
        q(k, i) = tr.at(row, tr.column("ql_" + s));
        dq(k, i) = tr.at(row, tr.column("dql_" + s));
        ddq(k, i) = (tr.at(row + 1, tr.column("dql_" + s)) - tr.at(row - 1, tr.column("dql_" + s))) / (2 * dt);
      }
    const double g = sc.model.gravity_m_s2;
    const Eigen::MatrixXd t_true = id::rigid_body_torque_Nm(truth, g, q, dq, ddq);
    const Eigen::MatrixXd t_id = id::rigid_body_torque_Nm(ident, g, q, dq, ddq);
    const Eigen::MatrixXd t_prior = id::rigid_body_torque_Nm(prior, g, q, dq, ddq);
    std::vector<double> rel, rel_prior;
    for (int i = 0; i < n; ++i) {
      rel.push_back((t_id.col(i) - t_true.col(i)).norm() / t_true.col(i).norm());
      rel_prior.push_back((t_prior.col(i) - t_true.col(i)).norm() / t_true.col(i).norm());
    }
    j["validation_rigid_body_torque_rel_rms"] = rel;
    j["validation_rigid_body_torque_rel_rms_prior"] = rel_prior;
  }

  // Tracking: exact, 30 % off (no friction model: the user has not identified it), identified.
  const double window_s = std::min(5.0, v.duration_s);
  const std::vector<double> exact = rms_last(tr, n, window_s);
  Scenario wrong = v;
  wrong.controller.theta_scale = sc.controller.theta_scale;
  wrong.controller.K_scale = sc.controller.K_scale;
  wrong.controller.J_scale = sc.controller.J_scale;
  wrong.controller.friction_compensation = {};
  const fj::sim::RunResult wrong_run = run_checked(wrong, "the validation with the model 30 % off");
  Scenario ident = v;
  auto scale_or_prior = [&](const std::vector<double>& s, int i) { return s.empty() ? 1.0 : s[static_cast<std::size_t>(i)]; };
  for (int i = 0; i < n; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    // Where a parameter is not identified the user keeps their guess (the 30 % error).
    const bool raw_j = regression && r.motor_inertia_kgm2[u].value > 0;
    const bool raw_k = regression && r.stiffness_Nm_per_rad[u].value > 0;
    ident.controller.K_scale.push_back(raw_k ? r.stiffness_Nm_per_rad[u].value / sc.model.stiffness_Nm_per_rad[u] : value_or(r.stiffness_Nm_per_rad[u], sc.model.stiffness_Nm_per_rad[u] * scale_or_prior(sc.controller.K_scale, i)) /
                                       sc.model.stiffness_Nm_per_rad[u]);
    ident.controller.J_scale.push_back(raw_j ? r.motor_inertia_kgm2[u].value / sc.model.motor_inertia_kgm2[u] : value_or(r.motor_inertia_kgm2[u], sc.model.motor_inertia_kgm2[u] * scale_or_prior(sc.controller.J_scale, i)) /
                                       sc.model.motor_inertia_kgm2[u]);
    ident.controller.friction_compensation.motor_coulomb_Nm[u] = value_or(r.motor_coulomb_friction_Nm[u], 0.0);
    ident.controller.friction_compensation.motor_viscous_Nms_per_rad[u] = value_or(r.motor_viscous_friction_Nms_per_rad[u], 0.0);
  }
  if (sc.model.type == "serial_chain") {
    // The model a user takes: the identified URDF (the estimate where the data see it, the prior
    // elsewhere).
    const ChainDescription urdf = fj::sim::load_urdf_chain((fs::path(identified_dir) / "robot.urdf").string());
    Eigen::VectorXd theta(10 * n);
    for (int i = 0; i < n; ++i) theta.segment<10>(10 * i) = urdf.link_params[static_cast<std::size_t>(i)];
    double miss_std = 0;
    Eigen::VectorXd pi = r.base.base_theta(theta);
    if (regression)
      for (int b = 0; b < r.base.count(); ++b) pi(b) = r.base_parameters[static_cast<std::size_t>(b)].value;
    ident.controller.theta_scale = theta_scale_for(truth, r, pi, miss_std);
    j["identified_model_base_miss_std"] = miss_std;
  } else {
    const std::vector<double> a_id = planar_params(fj::sim::load_urdf_chain((fs::path(identified_dir) / "robot.urdf").string()), sc.model.gravity_m_s2);
    const std::vector<double> a_true = model_planar_params(sc);
    for (std::size_t k = 0; k < a_id.size(); ++k) ident.controller.theta_scale.push_back(a_id[k] / a_true[k]);
    j["identified_planar_params_scale"] = ident.controller.theta_scale;
  }
  const fj::sim::RunResult ident_run = run_checked(ident, "the validation with the identified model");
  const std::vector<double> wrong_rms = rms_last(wrong_run.trace, n, window_s);
  const std::vector<double> ident_rms = rms_last(ident_run.trace, n, window_s);
  j["validation"] = v.name;
  j["tracking_model"] = regression ? "regression" : "model.json and robot.urdf, the guess where not identified";
  j["tracking_window_s"] = window_s;
  j["tracking_rms_rad"] = {{"exact", exact}, {"model_30_percent_off", wrong_rms}, {"identified", ident_rms}};
  j["diverged"] = {{"exact", exact_run.summary.value("diverged", true)},
                   {"model_30_percent_off", wrong_run.summary.value("diverged", true)},
                   {"identified", ident_run.summary.value("diverged", true)}};
  std::ofstream(out_path) << j.dump(2) << "\n";

  // The table.
  auto cell = [](const nlohmann::json& p) -> std::string {
    char b[96];
    if (!p["identified"].get<bool>()) return "not identified";
    std::snprintf(b, sizeof b, "%+.2f %% (%.1f std)", p["error_percent"].get<double>(), p["error_std"].get<double>());
    return b;
  };
  std::printf("\n%s (validation: %s, tracking rms over the last %.0f s)\n\n", sc.name.c_str(), v.name.c_str(), window_s);
  std::printf("| joint | deflection [counts rms] | K | J | Coulomb | viscous | rigid-body torque (prior) | tracking exact / identified / 30 %% off [rad] | ratio |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (int i = 0; i < n; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    std::printf("| %d | %.1f | %s | %s | %s | %s | %.2g %% (%.0f %%) | %.3g / %.3g / %.3g | %.2f |\n", i + 1,
                r.deflection_rms_counts(i), cell(j["stiffness_Nm_per_rad"][u]).c_str(),
                cell(j["motor_inertia_kgm2"][u]).c_str(), cell(j["motor_coulomb_friction_Nm"][u]).c_str(),
                cell(j["motor_viscous_friction_Nms_per_rad"][u]).c_str(),
                100 * j["validation_rigid_body_torque_rel_rms"][u].get<double>(),
                100 * j["validation_rigid_body_torque_rel_rms_prior"][u].get<double>(), exact[u], ident_rms[u],
                wrong_rms[u], ident_rms[u] / exact[u]);
  }
  if (link_friction) {
    std::printf("\n| joint | link viscous | link Coulomb (truth 0) |\n|---|---|---|\n");
    for (int i = 0; i < n; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      std::printf("| %d | %s | %s |\n", i + 1, cell(j["link_viscous_friction_Nms_per_rad"][u]).c_str(),
                  j["link_coulomb_friction_Nm"][u]["identified"].get<bool>() ? "identified (!)" : "not identified");
    }
  }
  for (int i = 0; i < n; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    for (const char* k : {"stiffness_Nm_per_rad", "motor_inertia_kgm2", "motor_coulomb_friction_Nm", "motor_viscous_friction_Nms_per_rad"})
      if (!j[k][u]["identified"].get<bool>())
        std::printf("joint %d %s: %s\n", i + 1, k, j[k][u]["reason"].get<std::string>().c_str());
  }
  std::printf("base parameters: %d, %d identified, worst %.2g std from the truth; condition number %.3g\n",
              j["base_parameters"]["count"].get<int>(), j["base_parameters"]["identified"].get<int>(),
              j["base_parameters"]["max_error_std"].get<double>(), r.condition_number);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fj-identify-proof: the closed-loop identification proof (make bench)"};
  app.require_subcommand(1);
  std::string templ, trajectory, out, truth_urdf, scenario, identified, log, validation;
  bool no_quantise = false, link_friction = false;
  bool regression = false;
  double delay_s = 0;
  CLI::App* ex = app.add_subcommand("excite", "run the excitation and write the log and the prior URDF");
  ex->add_option("--template", templ, "scenario with the hardware, plant and mismatched controller")->required();
  ex->add_option("--trajectory", trajectory, "fj-excite's output")->required();
  ex->add_option("--out", out, "output directory")->required();
  ex->add_option("--truth-urdf", truth_urdf, "the arm as a URDF (when the scenario's model is not a serial chain)");
  ex->add_flag("--exact-positions", no_quantise, "log the exact angles (the torque stays as the drive applies it)");
  CLI::App* ck = app.add_subcommand("check", "compare fj-identify's result with the truth and track with it");
  ck->add_option("--scenario", scenario, "the excitation (DIR/excite.yaml)")->required();
  ck->add_option("--identified", identified, "fj-identify's output directory (beside prior.urdf)")->required();
  ck->add_option("--log", log, "the log fj-identify read")->required();
  ck->add_option("--validation", validation, "the validation scenario (its trajectory and controller)")->required();
  ck->add_option("--truth-urdf", truth_urdf, "the arm as a URDF (when the scenario's model is not a serial chain)");
  ck->add_option("--torque-delay-s", delay_s, "fj-identify's --torque-delay-s");
  ck->add_flag("--link-friction", link_friction, "fj-identify's --link-friction");
  ck->add_flag("--regression-model", regression,
              "track with the regression's own values (K, J where positive, the base parameters) also where "
              "fj-identify reports them not identified, instead of the user's guess and the consistent URDF");
  ck->add_option("--out", out, "proof.json")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "fj-identify-proof: " << e.what() << "\n";
    return 2;
  }
  try {
    fj::sim::enable_serial_chains();
    if (*ex) return excite(templ, trajectory, truth_urdf, out, no_quantise);
    return check(scenario, identified, log, validation, truth_urdf, delay_s, link_friction, regression, out);
  } catch (const std::exception& e) {
    std::cerr << "fj-identify-proof: " << e.what() << "\n";
    return 2;
  }
}
