// Scenario files: YAML read with yaml-cpp, strict about keys (a typo is an error, not a default).
#include "fj/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "fj/control/adaptive_passivity_controller.hpp"
#include "fj/control/computed_torque_gains.hpp"
#include "fj/control/feedback_linearization_gains.hpp"
#include "fj/control/joint_impedance_controller.hpp"
#include "fj/control/motor_pd_gravity_controller.hpp"
#include "fj/control/passivity_based_controller.hpp"
#include "fj/control/singular_perturbation_controller.hpp"
#include "fj/control/torque_feedback_controller.hpp"
#include "fj/model/one_link_arm.hpp"
#include "fj/trajectory/fourier_series.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/sim/canopen_bus_config.hpp"
#include "fj/sim/plant.hpp"
#include "scenario_model.hpp"
#include "scenario_reader.hpp"

#ifndef FJ_SCENARIO_DIR
#define FJ_SCENARIO_DIR "host_sim/scenarios"
#endif

namespace fj::sim {
namespace {

using detail::Reader;


// The keys each controller type owns in `controller` (besides `type`).
std::vector<std::string> controller_keys(const std::string& type) {
  const std::vector<std::string> paper{"Lambda_l", "Lambda_m", "K_l", "K_m", "epsilon", "delta", "k0",
                                       "k_integration"};
  if (type == "nonadaptive") {
    std::vector<std::string> v = paper;
    v.push_back("model_scale");
    return v;
  }
  if (type == "adaptive") {  // no model to scale: its estimates start where the file says
    std::vector<std::string> v = paper;
    for (const char* k : {"r", "Gamma_theta", "Gamma_J", "Gamma_K", "theta_hat0", "J_hat0", "K_hat0"})
      v.push_back(k);
    return v;
  }
  if (type == "rigid_ct") return {"Kp", "Kd", "model_scale"};
  if (type == "motor_pd") return {"Kp", "Kd", "gravity_gradient_bound_Nm_per_rad", "model_scale"};
  if (type == "singular_perturbation") return {"Kp", "Kd", "K_f_Nms_per_rad", "model_scale"};
  if (type == "feedback_linearization")
    return {"k0_per_s4", "k1_per_s3", "k2_per_s2", "k3_per_s", "model_scale"};
  if (type == "passivity_based")
    return {"Lambda_per_s", "Kv_link_Nms_per_rad", "Kv_motor_Nms_per_rad", "model_scale"};
  if (type == "torque_feedback")
    return {"inertia_ratio", "Kp_Nm_per_rad", "Kd_Nms_per_rad", "offset_gain_per_s", "link_damping_s",
            "friction_observer_rad_s", "model_scale"};
  if (type == "adaptive_passivity")  // K and J from the (scaled) model; theta from theta_hat0
    return {"lead_corner_rad_s", "spring_share", "cross_position_per_s", "cross_lead", "adaptation_gain",
            "estimate_filter_rad_s", "motor_bandwidth_rad_s", "theta_hat0", "theta_min", "theta_max",
            "model_scale"};
  if (type == "joint_impedance")
    return {"stiffness_Nm_per_rad", "damping_Nms_per_rad", "inertia_ratio", "lower_limit_rad", "upper_limit_rad",
            "wall_width_rad", "wall_stiffness_Nm_per_rad", "wall_damping_Nms_per_rad", "velocity_limit_rad_s",
            "velocity_damping_Nms_per_rad", "model_scale"};
  return {};
}

std::vector<double> vector_or(const Reader& r, const YAML::Node& map, const char* key, int size,
                              double fallback, const std::string& path = "controller") {
  std::vector<double> v = r.vector(map, path, key, size, false);
  if (v.empty()) v.assign(static_cast<std::size_t>(size), fallback);
  return v;
}

// `controller`: the declared type's keys, plus the override's if one is given (fj-sim
// --controller). The effective type's keys are read; a baseline's missing keys take the core
// gains structs' defaults. When the override changes to or from motor_pd, Kp and Kd are not read
// (their units differ: N m/rad there, 1/s^2 and 1/s in the computed-torque laws).
ControllerSpec parse_controller(const Reader& r, const YAML::Node& ctl, int dof, int p,
                                const std::string& override_type) {
  ControllerSpec c;
  if (!ctl.IsMap()) r.fail("controller", "expected a mapping");
  const std::string declared = r.text(ctl, "controller", "type");
  c.type = override_type.empty() ? declared : override_type;
  std::vector<std::string> types = controller_types();
  for (const auto& t : interaction_law_types()) types.push_back(t);
  std::string known;
  for (const auto& t : types) known += (known.empty() ? "" : ", ") + t;
  for (const std::string& t : {declared, c.type})
    if (std::find(types.begin(), types.end(), t) == types.end())
      r.fail("controller.type", "unknown controller '" + t + "' (" + known + ")");
  std::set<std::string> allowed{"type"};
  for (const auto& t : {declared, c.type})
    for (const auto& k : controller_keys(t)) allowed.insert(k);
  // The motor friction feed-forward: every law built on ModelBasedLaw (not the paper's two).
  const auto ff_law = [](const std::string& t) { return t != "nonadaptive" && t != "adaptive"; };
  if (ff_law(declared) || ff_law(c.type)) allowed.insert("friction_compensation");
  for (const auto& kv : ctl) {
    const auto k = kv.first.as<std::string>();
    if (!allowed.count(k)) r.fail("controller." + k, "unknown key");
  }
  if (c.type == "nonadaptive" || c.type == "adaptive") {
    c.Lambda_l = r.matrix(ctl, "controller", "Lambda_l", dof);
    c.Lambda_m = r.matrix(ctl, "controller", "Lambda_m", dof);
    c.K_l = r.matrix(ctl, "controller", "K_l", dof);
    c.K_m = r.matrix(ctl, "controller", "K_m", dof);
    c.epsilon = r.number(ctl, "controller", "epsilon");
    c.delta = r.number(ctl, "controller", "delta");
    c.k0 = r.number(ctl, "controller", "k0");
    c.k_integration = r.text(ctl, "controller", "k_integration", std::string("energy"));
    if (c.k_integration != "energy" && c.k_integration != "euler")
      r.fail("controller.k_integration", "must be 'energy' or 'euler'");
  }
  if (c.type == "adaptive") {
    c.r = r.number(ctl, "controller", "r");
    c.Gamma_theta = r.matrix(ctl, "controller", "Gamma_theta", p);
    c.Gamma_J = r.matrix(ctl, "controller", "Gamma_J", dof);
    c.Gamma_K = r.matrix(ctl, "controller", "Gamma_K", dof);
    // A list, or `model`: start at the scenario model's own values.
    auto estimate = [&](const char* key, int size, std::vector<double>& out, bool& from_model) {
      const YAML::Node n = ctl[key];
      from_model = n && n.IsScalar() && n.as<std::string>() == "model";
      if (!from_model) out = r.vector(ctl, "controller", key, size);
    };
    estimate("theta_hat0", p, c.theta_hat0, c.theta_hat0_from_model);
    estimate("J_hat0", dof, c.J_hat0, c.J_hat0_from_model);
    estimate("K_hat0", dof, c.K_hat0, c.K_hat0_from_model);
  }
  if (c.type == "adaptive_passivity") {
    const AdaptivePassivityGains<double, 1, 1> d;
    c.lead_corner_rad_s = vector_or(r, ctl, "lead_corner_rad_s", dof, d.lead_corner_rad_s(0));
    c.spring_share = vector_or(r, ctl, "spring_share", dof, d.spring_share(0));
    c.motor_bandwidth_rad_s = vector_or(r, ctl, "motor_bandwidth_rad_s", dof, d.motor_bandwidth_rad_s(0));
    c.cross_position_per_s = r.number(ctl, "controller", "cross_position_per_s", d.cross_position_per_s);
    c.cross_lead = r.number(ctl, "controller", "cross_lead", d.cross_lead);
    c.estimate_filter_rad_s = r.number(ctl, "controller", "estimate_filter_rad_s", d.estimate_filter_rad_s);
    c.adaptation_gain = r.vector(ctl, "controller", "adaptation_gain", p, false);  // empty: per model
    // theta_hat0: a list, `model` (the controller model's theta), or absent (0: no knowledge).
    const YAML::Node n = ctl["theta_hat0"];
    c.theta_hat0_from_model = n && n.IsScalar() && n.as<std::string>() == "model";
    if (!c.theta_hat0_from_model) c.theta_hat0 = vector_or(r, ctl, "theta_hat0", p, 0.0);
    c.theta_min = r.vector(ctl, "controller", "theta_min", p, false);
    c.theta_max = r.vector(ctl, "controller", "theta_max", p, false);
    if (c.theta_min.empty() != c.theta_max.empty())
      r.fail("controller.theta_min", "theta_min and theta_max go together (the projection's box)");
  }
  const bool units_differ = declared != c.type && (declared == "motor_pd" || c.type == "motor_pd");
  const YAML::Node gains_src = units_differ ? YAML::Node(YAML::NodeType::Map) : ctl;  // Kp, Kd
  if (c.type == "rigid_ct" || c.type == "singular_perturbation") {
    const ComputedTorqueGains<double, 1> d;  // the same defaults as SingularPerturbationGains
    c.Kp = r.matrix(gains_src, "controller", "Kp", dof, d.Kp(0, 0));
    c.Kd = r.matrix(gains_src, "controller", "Kd", dof, d.Kd(0, 0));
  }
  if (c.type == "singular_perturbation")
    c.K_f_Nms_per_rad = vector_or(r, ctl, "K_f_Nms_per_rad", dof,
                                  SingularPerturbationGains<double, 1>{}.K_f_Nms_per_rad(0));
  if (c.type == "motor_pd") {
    const MotorPdGains<double, 1> d;
    c.Kp = r.matrix(gains_src, "controller", "Kp", dof, d.Kp(0, 0));
    c.Kd = r.matrix(gains_src, "controller", "Kd", dof, d.Kd(0, 0));
    c.gravity_gradient_bound_Nm_per_rad = r.number(
        ctl, "controller", "gravity_gradient_bound_Nm_per_rad", d.gravity_gradient_bound_Nm_per_rad);
  }
  if (c.type == "feedback_linearization") {
    const FeedbackLinearizationGains<double, 1> d;
    c.k0_per_s4 = vector_or(r, ctl, "k0_per_s4", dof, d.k0_per_s4(0));
    c.k1_per_s3 = vector_or(r, ctl, "k1_per_s3", dof, d.k1_per_s3(0));
    c.k2_per_s2 = vector_or(r, ctl, "k2_per_s2", dof, d.k2_per_s2(0));
    c.k3_per_s = vector_or(r, ctl, "k3_per_s", dof, d.k3_per_s(0));
  }
  if (c.type == "passivity_based") {
    const PassivityBasedGains<double, 1> d;
    c.Lambda_per_s = vector_or(r, ctl, "Lambda_per_s", dof, d.Lambda_per_s(0));
    c.Kv_link_Nms_per_rad = vector_or(r, ctl, "Kv_link_Nms_per_rad", dof, d.Kv_link_Nms_per_rad(0));
    c.Kv_motor_Nms_per_rad = vector_or(r, ctl, "Kv_motor_Nms_per_rad", dof, d.Kv_motor_Nms_per_rad(0));
  }
  if (c.type == "torque_feedback") {
    const TorqueFeedbackGains<double, 1> d;
    c.inertia_ratio = vector_or(r, ctl, "inertia_ratio", dof, d.inertia_ratio(0));
    c.Kp_Nm_per_rad = vector_or(r, ctl, "Kp_Nm_per_rad", dof, d.Kp_Nm_per_rad(0));
    c.Kd_Nms_per_rad = vector_or(r, ctl, "Kd_Nms_per_rad", dof, d.Kd_Nms_per_rad(0));
    c.offset_gain_per_s = vector_or(r, ctl, "offset_gain_per_s", dof, d.offset_gain_per_s(0));
    c.link_damping_s = vector_or(r, ctl, "link_damping_s", dof, d.link_damping_s(0));
    c.friction_observer_rad_s = r.vector(ctl, "controller", "friction_observer_rad_s", dof, false);
    for (double v : c.friction_observer_rad_s)
      if (!(v >= 0) || !std::isfinite(v)) r.fail("controller.friction_observer_rad_s", "must be >= 0");
  }
  if (c.type == "joint_impedance") {
    const JointImpedanceGains<double, 1> d;
    const auto at_least = [&](const char* key, double fallback, double low, bool above) {
      std::vector<double> v = vector_or(r, ctl, key, dof, fallback);
      for (double x : v)
        if (above ? !(x > low) : !(x >= low)) r.fail(std::string("controller.") + key, std::string("must be ") + (above ? "> " : ">= ") + std::to_string(static_cast<int>(low)));
      return v;
    };
    c.stiffness_Nm_per_rad = at_least("stiffness_Nm_per_rad", d.stiffness_Nm_per_rad(0), 0, false);
    c.damping_Nms_per_rad = at_least("damping_Nms_per_rad", d.damping_Nms_per_rad(0), 0, false);
    c.inertia_ratio = at_least("inertia_ratio", d.inertia_ratio(0), 1, false);
    c.lower_limit_rad = r.vector(ctl, "controller", "lower_limit_rad", dof, false);
    c.upper_limit_rad = r.vector(ctl, "controller", "upper_limit_rad", dof, false);
    if (c.lower_limit_rad.empty() != c.upper_limit_rad.empty())
      r.fail("controller.lower_limit_rad", "lower_limit_rad and upper_limit_rad go together (the walls)");
    c.wall_width_rad = at_least("wall_width_rad", d.guard.wall_width_rad(0), 0, false);
    for (std::size_t i = 0; i < c.lower_limit_rad.size(); ++i)
      if (!(c.lower_limit_rad[i] + c.wall_width_rad[i] < c.upper_limit_rad[i] - c.wall_width_rad[i]))
        r.fail("controller.upper_limit_rad[" + std::to_string(i) + "]",
               "must exceed lower_limit_rad by more than 2 wall_width_rad");
    c.wall_stiffness_Nm_per_rad = at_least("wall_stiffness_Nm_per_rad", 0, 0, false);
    c.wall_damping_Nms_per_rad = at_least("wall_damping_Nms_per_rad", 0, 0, false);
    c.velocity_limit_rad_s = r.vector(ctl, "controller", "velocity_limit_rad_s", dof, false);
    for (double x : c.velocity_limit_rad_s)
      if (!(x > 0)) r.fail("controller.velocity_limit_rad_s", "must be > 0");
    c.velocity_damping_Nms_per_rad = at_least("velocity_damping_Nms_per_rad", 0, 0, false);
  }
  if (const YAML::Node fc = ctl["friction_compensation"]; fc && ff_law(c.type)) {
    const std::string fp = "controller.friction_compensation";
    if (!fc.IsMap()) r.fail(fp, "expected a mapping");
    r.check_keys(fc, fp, {"motor_coulomb_Nm", "motor_stribeck_Nm", "motor_stribeck_velocity_rad_s",
                          "motor_viscous_Nms_per_rad", "smoothing_velocity_rad_s"});
    FrictionCompensationSpec& f = c.friction_compensation;
    f.enabled = true;
    auto non_negative = [&](const char* key) {
      std::vector<double> v = r.vector(fc, fp, key, dof, false);
      for (double x : v)
        if (!(x >= 0) || !std::isfinite(x)) r.fail(fp + "." + key, "must be >= 0");
      return v;
    };
    f.motor_coulomb_Nm = non_negative("motor_coulomb_Nm");
    f.motor_stribeck_Nm = non_negative("motor_stribeck_Nm");
    f.motor_stribeck_velocity_rad_s = non_negative("motor_stribeck_velocity_rad_s");
    f.motor_viscous_Nms_per_rad = non_negative("motor_viscous_Nms_per_rad");
    f.smoothing_velocity_rad_s = r.number(fc, fp, "smoothing_velocity_rad_s", f.smoothing_velocity_rad_s);
    if (!(f.smoothing_velocity_rad_s > 0) || !std::isfinite(f.smoothing_velocity_rad_s))
      r.fail(fp + ".smoothing_velocity_rad_s", "must be > 0");
    for (std::size_t i = 0; i < f.motor_stribeck_Nm.size(); ++i)
      if (f.motor_stribeck_Nm[i] > 0 &&
          (f.motor_stribeck_velocity_rad_s.empty() || !(f.motor_stribeck_velocity_rad_s[i] > 0)))
        r.fail(fp + ".motor_stribeck_velocity_rad_s", "must be > 0 where motor_stribeck_Nm is");
  }
  if (const YAML::Node ms = ctl["model_scale"]; ms && c.type != "adaptive") {
    const std::string mp = "controller.model_scale";
    r.check_keys(ms, mp, {"theta_scale", "J_scale", "K_scale"});
    c.theta_scale = vector_or(r, ms, "theta_scale", p, 1.0, mp);
    c.J_scale = vector_or(r, ms, "J_scale", dof, 1.0, mp);
    c.K_scale = vector_or(r, ms, "K_scale", dof, 1.0, mp);
    for (const auto* v : {&c.theta_scale, &c.J_scale, &c.K_scale})
      for (double f : *v)
        if (!(f > 0)) r.fail(mp, "factors must be > 0");
  }
  return c;
}

}  // namespace

namespace {
// A relative drives file (a CANopen bus file) is looked up beside the scenario file, then in
// host_sim/drives/.
std::string resolve_drives_file(const std::string& file, const std::string& origin) {
  namespace fs = std::filesystem;
  const fs::path p(file);
  if (p.is_absolute()) return p.string();
  for (const fs::path& dir : {fs::path(origin).parent_path(), fs::path(FJ_DRIVES_DIR)}) {
    const fs::path c = dir / p;
    if (fs::is_regular_file(c)) return fs::absolute(c).lexically_normal().string();
  }
  return file;  // the reader reports it missing
}
}  // namespace

std::string resolve_scenario_path(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  if (fs::is_regular_file(name_or_path)) return name_or_path;
  const char* env = std::getenv("FJ_SCENARIO_DIR");
  const fs::path dir = env ? fs::path(env) : fs::path(FJ_SCENARIO_DIR);
  const fs::path candidate = dir / (name_or_path + ".yaml");
  if (fs::is_regular_file(candidate)) return candidate.string();
  throw ScenarioError(name_or_path + ": no such scenario file, and no " + candidate.string());
}

Scenario load_scenario(const std::string& path, const std::string& controller_type,
                       const std::string& robot_override) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path, controller_type, robot_override);
}

Scenario parse_scenario(const std::string& text, const std::string& origin,
                        const std::string& controller_type, const std::string& robot_override) {
  const Reader r(origin);
  // YAML is Unicode text; every string read from it ends up in summary.json.
  try {
    (void)nlohmann::json(text).dump();
  } catch (const nlohmann::json::type_error&) {
    throw ScenarioError(origin + ": not UTF-8 text");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(origin + ": not valid YAML: " + e.msg + " (line " +
                        std::to_string(e.mark.line + 1) + ")");
  }
  if (!root || root.IsNull()) r.fail("", "empty file");
  // A summary.json written by fj-sim carries the resolved scenario under `params`.
  if (root.IsMap() && root["params"] && root["summary_version"]) root = root["params"];

  r.check_keys(root, "",
               {"name", "description", "duration_s", "control", "model", "plant", "trajectory", "external_torques", "interaction", "joint_walls",
                "controller", "initial_state", "divergence_threshold_rad", "path", "hardware", "faults",
                "operator"});
  Scenario s;
  s.name = r.text(root, "", "name");
  s.description = r.text(root, "", "description", std::string{});
  s.duration_s = r.number(root, "", "duration_s");
  if (!(s.duration_s > 0)) r.fail("duration_s", "must be > 0");
  s.divergence_threshold_rad = r.number(root, "", "divergence_threshold_rad", 10.0);
  if (!(s.divergence_threshold_rad > 0)) r.fail("divergence_threshold_rad", "must be > 0");

  const YAML::Node control = r.child(root, "", "control", true);
  r.check_keys(control, "control", {"period_s", "plant_substeps"});
  s.period_s = r.number(control, "control", "period_s");
  const double substeps = r.number(control, "control", "plant_substeps");
  if (substeps < 1 || substeps > 1000 || std::floor(substeps) != substeps)
    r.fail("control.plant_substeps", "must be an integer in [1, 1000]");
  s.plant_substeps = static_cast<int>(substeps);
  if (!(s.period_s > 0)) r.fail("control.period_s", "must be > 0");

  // Model (scenario_model.cpp).
  s.model = detail::parse_model(r, r.child(root, "", "model", true), origin, robot_override);
  const int dof = s.model.dof();

  // Plant.
  if (const YAML::Node plant = root["plant"]) {
    r.check_keys(plant, "plant",
                 {"link_viscous_Nms_per_rad", "motor_viscous_Nms_per_rad", "torque_limit_Nm",
                  "motor_coulomb_Nm", "motor_stribeck_Nm", "motor_stribeck_velocity_rad_s",
                  "link_coulomb_Nm", "link_stribeck_Nm", "link_stribeck_velocity_rad_s",
                  "friction_smoothing_velocity_rad_s"});
    auto non_negative = [&](const char* key) {
      std::vector<double> v = r.vector(plant, "plant", key, dof, false);
      for (double x : v)
        if (!(x >= 0)) r.fail(std::string("plant.") + key, "must be >= 0");
      return v;
    };
    s.plant.link_viscous_Nms_per_rad = non_negative("link_viscous_Nms_per_rad");
    s.plant.motor_viscous_Nms_per_rad = non_negative("motor_viscous_Nms_per_rad");
    if (plant["torque_limit_Nm"] && !plant["torque_limit_Nm"].IsNull())
      s.plant.torque_limit_Nm = r.vector(plant, "plant", "torque_limit_Nm", dof);
    for (double v : s.plant.torque_limit_Nm)
      if (!(v > 0)) r.fail("plant.torque_limit_Nm", "must be > 0 (or null for none)");
    PlantSpec& ps = s.plant;
    ps.motor_coulomb_Nm = non_negative("motor_coulomb_Nm");
    ps.motor_stribeck_Nm = non_negative("motor_stribeck_Nm");
    ps.motor_stribeck_velocity_rad_s = non_negative("motor_stribeck_velocity_rad_s");
    ps.link_coulomb_Nm = non_negative("link_coulomb_Nm");
    ps.link_stribeck_Nm = non_negative("link_stribeck_Nm");
    ps.link_stribeck_velocity_rad_s = non_negative("link_stribeck_velocity_rad_s");
    ps.friction_smoothing_velocity_rad_s =
        r.number(plant, "plant", "friction_smoothing_velocity_rad_s", ps.friction_smoothing_velocity_rad_s);
    if (!(ps.friction_smoothing_velocity_rad_s > 0) || !std::isfinite(ps.friction_smoothing_velocity_rad_s))
      r.fail("plant.friction_smoothing_velocity_rad_s", "must be > 0");
    for (const char* side : {"motor", "link"}) {
      const bool motor = side[0] == 'm';
      const auto& fs = motor ? ps.motor_stribeck_Nm : ps.link_stribeck_Nm;
      const auto& vs = motor ? ps.motor_stribeck_velocity_rad_s : ps.link_stribeck_velocity_rad_s;
      for (std::size_t i = 0; i < fs.size(); ++i)
        if (fs[i] > 0 && (vs.empty() || !(vs[i] > 0)))
          r.fail(std::string("plant.") + side + "_stribeck_velocity_rad_s",
                 std::string("must be > 0 where ") + side + "_stribeck_Nm is");
    }
    // The tanh's slope at rest, (F_c + F_s) / v_e, is a damper on the rotor: RK4 is stable on
    // it while h (F_c + F_s) / (v_e J) < 2.78 (fj/model/joint_friction.hpp).
    const double h = s.period_s / s.plant_substeps;
    for (std::size_t i = 0; i < static_cast<std::size_t>(dof); ++i) {
      const double f = (ps.motor_coulomb_Nm.empty() ? 0 : ps.motor_coulomb_Nm[i]) +
                       (ps.motor_stribeck_Nm.empty() ? 0 : ps.motor_stribeck_Nm[i]);
      const double J = i < s.model.motor_inertia_kgm2.size() ? s.model.motor_inertia_kgm2[i] : 0;
      if (f > 0 && J > 0 && h * f / (ps.friction_smoothing_velocity_rad_s * J) >= 2.5)
        r.fail("plant.friction_smoothing_velocity_rad_s",
               "too small for joint " + std::to_string(i + 1) + "'s motor friction: RK4 at " +
                   std::to_string(h) + " s needs it above " +
                   std::to_string(h * f / (2.5 * J)) + " rad/s (or more plant_substeps)");
    }
  }

  // Trajectory.
  const YAML::Node traj = r.child(root, "", "trajectory", true);
  s.trajectory.type = r.text(traj, "trajectory", "type");
  if (s.trajectory.type == "sinusoid") {
    r.check_keys(traj, "trajectory", {"type", "offset_rad", "amplitude_rad", "frequency_rad_s", "phase_rad", "stream"});
    s.trajectory.offset_rad = r.vector(traj, "trajectory", "offset_rad", dof);
    s.trajectory.amplitude_rad = r.vector(traj, "trajectory", "amplitude_rad", dof);
    s.trajectory.frequency_rad_s = r.vector(traj, "trajectory", "frequency_rad_s", dof);
    s.trajectory.phase_rad = r.vector(traj, "trajectory", "phase_rad", dof, false);
    if (s.trajectory.phase_rad.empty()) s.trajectory.phase_rad.assign(static_cast<std::size_t>(dof), 0.0);
  } else if (s.trajectory.type == "rest_to_rest") {
    r.check_keys(traj, "trajectory", {"type", "start_rad", "goal_rad", "start_s", "move_duration_s", "stream"});
    s.trajectory.start_rad = r.vector(traj, "trajectory", "start_rad", dof);
    s.trajectory.goal_rad = r.vector(traj, "trajectory", "goal_rad", dof);
    s.trajectory.start_s = r.number(traj, "trajectory", "start_s", 0.0);
    s.trajectory.move_duration_s = r.number(traj, "trajectory", "move_duration_s");
    if (!(s.trajectory.move_duration_s > 0)) r.fail("trajectory.move_duration_s", "must be > 0");
  } else if (s.trajectory.type == "fourier") {
    r.check_keys(traj, "trajectory", {"type", "period_s", "q0_rad", "a", "b", "stream"});
    s.trajectory.period_s = r.number(traj, "trajectory", "period_s");
    if (!(s.trajectory.period_s > 0)) r.fail("trajectory.period_s", "must be > 0");
    s.trajectory.q0_rad = r.vector(traj, "trajectory", "q0_rad", dof);
    // a and b: dof rows of the same length L, 1 <= L <= kFourierMaxHarmonics.
    for (const char* key : {"a", "b"}) {
      const YAML::Node m = r.child(traj, "trajectory", key, true);
      const std::string k = std::string("trajectory.") + key;
      if (!m.IsSequence() || static_cast<int>(m.size()) != dof)
        r.fail(k, "expected " + std::to_string(dof) + " rows (one per joint) of harmonic amplitudes [rad/s]");
      Matrix& out = key[0] == 'a' ? s.trajectory.fourier_a_rad_s : s.trajectory.fourier_b_rad_s;
      for (std::size_t i = 0; i < m.size(); ++i) {
        const std::string rk = k + "[" + std::to_string(i) + "]";
        if (!m[i].IsSequence() || m[i].size() < 1 || static_cast<int>(m[i].size()) > kFourierMaxHarmonics)
          r.fail(rk, "expected a list of 1 to " + std::to_string(kFourierMaxHarmonics) + " numbers");
        std::vector<double> row;
        for (std::size_t l = 0; l < m[i].size(); ++l) row.push_back(r.number(m[i][l], rk + "[" + std::to_string(l) + "]"));
        if (!out.empty() && row.size() != out.front().size()) r.fail(rk, "every row needs the same number of harmonics");
        out.push_back(row);
      }
    }
    if (s.trajectory.fourier_a_rad_s.front().size() != s.trajectory.fourier_b_rad_s.front().size())
      r.fail("trajectory.b", "needs as many harmonics as trajectory.a");
  } else {
    r.fail("trajectory.type", "unknown trajectory '" + s.trajectory.type + "' (sinusoid, rest_to_rest, fourier)");
  }
  if (const YAML::Node st = traj["stream"]) {
    const std::string sp = "trajectory.stream";
    r.check_keys(st, sp, {"period_s", "lookahead_samples"});
    s.trajectory.stream_period_s = r.number(st, sp, "period_s");
    const double la = r.number(st, sp, "lookahead_samples", 6.0);
    if (!(s.trajectory.stream_period_s > 0) || s.trajectory.stream_period_s > 1.0)
      r.fail(sp + ".period_s", "must be in (0, 1] s");
    if (std::floor(la) != la || la < 5 || la > 16)
      r.fail(sp + ".lookahead_samples", "must be an integer in [5, 16]");
    s.trajectory.stream_lookahead_samples = static_cast<int>(la);
  }

  // Controller. Gain values are validated by the controller itself (fj::ConfigStatus).
  const YAML::Node ctl = r.child(root, "", "controller", true);
  s.controller = parse_controller(r, ctl, dof, s.model.param_count(), controller_type);
  // Initial state.
  const YAML::Node init = r.child(root, "", "initial_state", true);
  r.check_keys(init, "initial_state", {"ql_rad", "dql_rad_s", "qm_rad", "dqm_rad_s"});
  s.initial.ql_rad = r.vector(init, "initial_state", "ql_rad", dof);
  s.initial.dql_rad_s = r.vector(init, "initial_state", "dql_rad_s", dof);
  s.initial.dqm_rad_s = r.vector(init, "initial_state", "dqm_rad_s", dof);
  if (init["qm_rad"] && init["qm_rad"].IsScalar() && init["qm_rad"].Scalar() == "static") {
    s.initial.qm_static = true;
    s.initial.qm_rad = detail::static_qm(s.model, s.initial.ql_rad);
  } else {
    s.initial.qm_rad = r.vector(init, "initial_state", "qm_rad", dof);
  }

  s.path = r.text(root, "", "path", std::string("direct"));
  if (s.path != "direct" && s.path != "firmware") r.fail("path", "must be 'direct' or 'firmware'");
  if (const YAML::Node hw = root["hardware"]) {
    const std::string hp = "hardware";
    r.check_keys(hw, hp,
                 {"gear_ratio", "link_encoder_counts_per_rev", "link_encoder_noise_counts",
                  "link_velocity", "motor_velocity", "estimator_bandwidth_rad_s", "bus_bitrate_bps",
                  "bus_latency_us", "bus_latency_jitter_us", "bus_drop_probability", "seed",
                  "watchdog_timeout_us", "loop_torque_limit_Nm", "loop_torque_slew_Nm_per_s",
                  "stale_after_s", "heartbeat_timeout_s", "max_deflection_rad", "max_start_offset_rad", "start_blend_s", "drive_protocol",
                  "cia402_rated_torque_mNm", "cia402_counts_per_rev", "cia402_boot", "cia402_boot_bus", "bus_of_joint", "planner_bus", "link_encoder_frames", "bus_data_bitrate_bps",
                  "delay_compensation", "link_age_ticks", "motor_age_ticks", "command_delay_us", "prediction_substeps"});
    auto& h = s.hardware;
    h.gear_ratio = r.vector(hw, hp, "gear_ratio", dof, false);
    h.link_encoder_counts_per_rev = r.vector(hw, hp, "link_encoder_counts_per_rev", dof, false);
    h.link_encoder_noise_counts = r.vector(hw, hp, "link_encoder_noise_counts", dof, false);
    h.loop_torque_limit_Nm = r.vector(hw, hp, "loop_torque_limit_Nm", dof, false);
    h.max_deflection_rad = r.vector(hw, hp, "max_deflection_rad", dof, false);
    for (double v : h.max_deflection_rad)
      if (!(v > 0)) r.fail("hardware.max_deflection_rad", "must be > 0 (omit the key for the limit derived from the torque limit and the stiffness; .inf turns the check off)");
    h.max_start_offset_rad = r.vector(hw, hp, "max_start_offset_rad", dof, false);
    for (double v : h.max_start_offset_rad)
      if (!(v > 0)) r.fail("hardware.max_start_offset_rad", "must be > 0 (a value beyond the joints' travel, e.g. 1e3, turns the check off)");
    h.start_blend_s = r.number(hw, hp, "start_blend_s", 0.0);
    if (h.start_blend_s < 0) r.fail("hardware.start_blend_s", "must be >= 0 (0: off)");
    h.link_velocity = r.text(hw, hp, "link_velocity", std::string("reported"));
    h.motor_velocity = r.text(hw, hp, "motor_velocity", std::string("reported"));
    for (const auto* v : {&h.link_velocity, &h.motor_velocity})
      if (*v != "reported" && *v != "estimated")
        r.fail("hardware.link_velocity", "must be 'reported' or 'estimated'");
    h.estimator_bandwidth_rad_s = r.number(hw, hp, "estimator_bandwidth_rad_s", h.estimator_bandwidth_rad_s);
    h.bus_bitrate_bps = r.number(hw, hp, "bus_bitrate_bps", 0.0);
    h.bus_latency_us = r.number(hw, hp, "bus_latency_us", 0.0);
    h.bus_latency_jitter_us = r.number(hw, hp, "bus_latency_jitter_us", 0.0);
    h.bus_drop_probability = r.number(hw, hp, "bus_drop_probability", 0.0);
    h.seed = r.number(hw, hp, "seed", h.seed);
    h.drive_protocol = r.text(hw, hp, "drive_protocol", std::string("odrive"));
    if (h.drive_protocol != "odrive" && h.drive_protocol != "cia402")
      r.fail("hardware.drive_protocol", "must be 'odrive' or 'cia402'");
    h.cia402_rated_torque_mNm = r.number(hw, hp, "cia402_rated_torque_mNm", h.cia402_rated_torque_mNm);
    h.cia402_counts_per_rev = r.number(hw, hp, "cia402_counts_per_rev", h.cia402_counts_per_rev);
    h.cia402_boot = r.text(hw, hp, "cia402_boot", std::string("none"));
    if (h.cia402_boot != "none" && h.cia402_boot != "sdo")
      r.fail("hardware.cia402_boot", "must be 'none' or 'sdo'");
    else if (h.cia402_boot == "sdo" && h.drive_protocol != "cia402")
      r.fail("hardware.cia402_boot", "'sdo' needs drive_protocol: cia402");
    for (double v : {h.cia402_rated_torque_mNm, h.cia402_counts_per_rev})
      if (!(v >= 1 && v <= 4294967295.0) || std::floor(v) != v)
        r.fail("hardware.cia402_rated_torque_mNm", "CiA 402 scalings must be integers in [1, 2^32)");
    if (hw["cia402_boot_bus"]) {
      const std::string key = "hardware.cia402_boot_bus";
      if (h.cia402_boot != "sdo") r.fail(key, "needs cia402_boot: sdo");
      h.cia402_boot_bus = resolve_drives_file(r.text(hw, hp, "cia402_boot_bus"), origin);
      const canopen::BusConfig bus = canopen::configure_bus(h.cia402_boot_bus);
      if (!bus.ok()) r.fail(key, bus.describe());
      if (bus.drives.size() != static_cast<std::size_t>(dof))
        r.fail(key, h.cia402_boot_bus + " has " + std::to_string(bus.drives.size()) + " drives; the arm has " +
                        std::to_string(dof) + " joints");
      for (std::size_t j = 0; j < bus.drives.size(); ++j) {
        const canopen::BusNode& n = bus.drives[j].node;
        const std::string w = h.cia402_boot_bus + ": nodes[" + std::to_string(j) + "]";
        if (n.node_id != j + 1)
          r.fail(key, w + ".node_id: " + std::to_string(n.node_id) + "; joint " + std::to_string(j + 1) +
                          "'s drive is node " + std::to_string(j + 1) + " (nodes 1..N in joint order)");
        // The loop scales its torque by hardware.cia402_rated_torque_mNm, the drive by the 0x6076
        // the boot writes: they must agree, or every command is scaled wrong.
        if (static_cast<double>(n.boot.rated_torque_mNm) != h.cia402_rated_torque_mNm)
          r.fail(key, w + ".rated_torque_mNm: " + std::to_string(n.boot.rated_torque_mNm) +
                          " (0x6076), but hardware.cia402_rated_torque_mNm is " +
                          std::to_string(static_cast<std::uint64_t>(h.cia402_rated_torque_mNm)));
        h.cia402_boot_tables.push_back(bus.drives[j].table);
      }
    }
    h.loop_torque_slew_Nm_per_s = r.number(hw, hp, "loop_torque_slew_Nm_per_s", h.loop_torque_slew_Nm_per_s);
    h.stale_after_s = r.number(hw, hp, "stale_after_s", h.stale_after_s);
    h.heartbeat_timeout_s = r.number(hw, hp, "heartbeat_timeout_s", h.heartbeat_timeout_s);
    // Absent: twice the staleness limit (hardware_defaults.hpp); 0 turns it off.
    h.watchdog_timeout_us = r.number(hw, hp, "watchdog_timeout_us",
                                     hardware_defaults::watchdog_timeout_us(-1, h.stale_after_s));
    if (!(h.stale_after_s > 0) || !(h.heartbeat_timeout_s > 0) || h.stale_after_s > 1e3 ||
        h.heartbeat_timeout_s > 1e3)
      r.fail("hardware", "stale_after_s and heartbeat_timeout_s must be in (0, 1000] s");
    if (h.bus_drop_probability < 0 || h.bus_drop_probability > 1)
      r.fail("hardware.bus_drop_probability", "must be in [0, 1]");
    for (double v : {h.bus_bitrate_bps, h.bus_latency_us, h.bus_latency_jitter_us, h.seed,
                     h.watchdog_timeout_us})
      if (v < 0 || std::floor(v) != v) r.fail("hardware", "bitrate, latencies, seed and watchdog must be non-negative integers");
    for (double v : h.link_encoder_counts_per_rev)
      if (v < 2 || v > 2147483647.0 || std::floor(v) != v)
        r.fail("hardware.link_encoder_counts_per_rev", "must be an integer in [2, 2^31)");
    for (double v : h.gear_ratio)
      if (v == 0) r.fail("hardware.gear_ratio", "must be nonzero");
    h.link_encoder_frames = r.text(hw, hp, "link_encoder_frames", std::string("classic"));
    if (h.link_encoder_frames != "classic" && h.link_encoder_frames != "can_fd")
      r.fail("hardware.link_encoder_frames", "must be 'classic' or 'can_fd'");
    h.bus_data_bitrate_bps = r.number(hw, hp, "bus_data_bitrate_bps", 0.0);
    if (h.bus_data_bitrate_bps < 0 || std::floor(h.bus_data_bitrate_bps) != h.bus_data_bitrate_bps)
      r.fail("hardware.bus_data_bitrate_bps", "must be a non-negative integer (0: the nominal bit rate)");
    h.bus_of_joint = r.vector(hw, hp, "bus_of_joint", dof, false);
    h.planner_bus = r.number(hw, hp, "planner_bus", 0.0);
    std::vector<bool> used(hardware_defaults::kMaxBuses, false);
    double largest = 0;
    for (double v : h.bus_of_joint) {
      if (!(v >= 0 && v < hardware_defaults::kMaxBuses) || std::floor(v) != v) {
        r.fail("hardware.bus_of_joint", "bus indices must be integers in [0, " +
                                            std::to_string(hardware_defaults::kMaxBuses - 1) + "]");
        break;
      }
      used[static_cast<std::size_t>(v)] = true;
      largest = std::max(largest, v);
    }
    for (int b = 0; !h.bus_of_joint.empty() && b <= static_cast<int>(largest); ++b)
      if (!used[static_cast<std::size_t>(b)])
        r.fail("hardware.bus_of_joint", "bus " + std::to_string(b) + " carries no joint (number the buses 0, 1, ... without gaps)");
    if (!(h.planner_bus >= 0 && h.planner_bus <= largest) || std::floor(h.planner_bus) != h.planner_bus)
      r.fail("hardware.planner_bus", "must be the index of a bus of bus_of_joint");
    h.delay_compensation = r.text(hw, hp, "delay_compensation", std::string("none"));
    if (h.delay_compensation != "none" && h.delay_compensation != "predict")
      r.fail("hardware.delay_compensation", "must be 'none' or 'predict'");
    h.link_age_ticks = r.number(hw, hp, "link_age_ticks", -1.0);
    h.motor_age_ticks = r.number(hw, hp, "motor_age_ticks", -1.0);
    for (double v : {h.link_age_ticks, h.motor_age_ticks})
      if (v != -1.0 && (!(v >= 0 && v <= 3) || std::floor(v) != v))
        r.fail("hardware.link_age_ticks", "feedback ages must be whole ticks in [0, 3] (omit for the protocol's)");
    h.command_delay_us = r.number(hw, hp, "command_delay_us", -1.0);
    if (h.command_delay_us != -1.0 && !(h.command_delay_us >= 0 && h.command_delay_us < s.period_s * 1e6))
      r.fail("hardware.command_delay_us", "must be in [0, period) (omit for the wire's)");
    h.prediction_substeps = r.number(hw, hp, "prediction_substeps", 4.0);
    if (!(h.prediction_substeps >= 1 && h.prediction_substeps <= 16) || std::floor(h.prediction_substeps) != h.prediction_substeps)
      r.fail("hardware.prediction_substeps", "must be an integer in [1, 16]");
  }
  if (const YAML::Node fl = root["faults"]) {
    const std::string fp = "faults";
    r.check_keys(fl, fp,
                 {"silence_at_s", "silence_for_s", "reboot_drive", "reboot_at_s", "glitch_encoder",
                  "glitch_at_s", "glitch_frames", "malformed_at_s", "random", "cia402_wrong_identity",
                  "cia402_sdo_silent", "cia402_read_only"});
    auto& f = s.faults;
    auto joint = [&](const char* key) {
      const double v = r.number(fl, fp, key, -1.0);
      if (v != -1.0 && (v < 0 || v >= dof || std::floor(v) != v))
        r.fail(fp + "." + key, "must be a joint index in 0.." + std::to_string(dof - 1));
      return static_cast<int>(v);
    };
    auto at = [&](const char* key) {
      const double v = r.number(fl, fp, key, -1.0);
      if (v < 0 && v != -1.0) r.fail(fp + "." + key, "must be >= 0 (omit the key: not injected)");
      return v;
    };
    f.silence_at_s = at("silence_at_s");
    f.silence_for_s = r.number(fl, fp, "silence_for_s", 0.0);
    f.reboot_drive = joint("reboot_drive");
    f.reboot_at_s = at("reboot_at_s");
    f.glitch_encoder = joint("glitch_encoder");
    f.glitch_at_s = at("glitch_at_s");
    const double gf = r.number(fl, fp, "glitch_frames", 1.0);
    if (gf < 1 || gf > 1000 || std::floor(gf) != gf) r.fail(fp + ".glitch_frames", "must be an integer in 1..1000");
    f.glitch_frames = static_cast<int>(gf);
    f.malformed_at_s = at("malformed_at_s");
    f.cia402_wrong_identity = joint("cia402_wrong_identity");
    f.cia402_sdo_silent = joint("cia402_sdo_silent");
    if (const YAML::Node ro = fl["cia402_read_only"]) {
      const std::string rp = fp + ".cia402_read_only";
      r.check_keys(ro, rp, {"joint", "index", "subindex"});
      const double j = r.number(ro, rp, "joint");
      if (j < 0 || j >= dof || std::floor(j) != j) r.fail(rp + ".joint", "must be a joint index in 0.." + std::to_string(dof - 1));
      f.cia402_read_only_joint = static_cast<int>(j);
      // The object's index as YAML writes it: 0x6076 or 24694.
      const std::string idx = r.text(ro, rp, "index");
      char* end = nullptr;
      const unsigned long v = std::strtoul(idx.c_str(), &end, 0);
      if (idx.empty() || *end != '\0' || v < 1 || v > 0xFFFF) r.fail(rp + ".index", "must be an object index 0x0001..0xFFFF");
      f.cia402_read_only_index = static_cast<std::uint16_t>(v);
      const double sub = r.number(ro, rp, "subindex", 0.0);
      if (sub < 0 || sub > 255 || std::floor(sub) != sub) r.fail(rp + ".subindex", "must be an integer in 0..255");
      f.cia402_read_only_subindex = static_cast<std::uint8_t>(sub);
    }
    if ((f.cia402_wrong_identity >= 0 || f.cia402_sdo_silent >= 0 || f.cia402_read_only_joint >= 0) &&
        s.hardware.drive_protocol != "cia402")
      r.fail(fp + ".cia402_wrong_identity", "the cia402_* faults need hardware.drive_protocol: cia402");
    if ((f.silence_at_s >= 0) != (f.silence_for_s > 0))
      r.fail(fp + ".silence_for_s", "silence_at_s and silence_for_s (> 0) go together");
    if ((f.reboot_drive >= 0) != (f.reboot_at_s >= 0))
      r.fail(fp + ".reboot_at_s", "reboot_drive and reboot_at_s go together");
    if ((f.glitch_encoder >= 0) != (f.glitch_at_s >= 0))
      r.fail(fp + ".glitch_at_s", "glitch_encoder and glitch_at_s go together");
    if (const YAML::Node rn = fl["random"]) {
      const std::string rp = fp + ".random";
      r.check_keys(rn, rp, {"seed", "interval_s", "loss_burst_s", "kinds", "max_garbage_frames"});
      auto& rf = f.random;
      const double seed = r.number(rn, rp, "seed");
      if (!(seed >= 0 && seed < 9007199254740992.0) || std::floor(seed) != seed)
        r.fail(rp + ".seed", "must be an integer in 0..2^53");
      rf.seed = static_cast<std::uint64_t>(seed);
      const std::vector<double> iv = r.vector(rn, rp, "interval_s", 2);
      if (!(iv[0] > 0 && iv[1] >= iv[0]))
        r.fail(rp + ".interval_s", "must be [min, max] with 0 < min <= max (seconds between faults)");
      rf.min_interval_s = iv[0];
      rf.max_interval_s = iv[1];
      rf.loss_burst_s = r.number(rn, rp, "loss_burst_s", rf.loss_burst_s);
      if (!(rf.loss_burst_s > 0)) r.fail(rp + ".loss_burst_s", "must be > 0");
      const double mg = r.number(rn, rp, "max_garbage_frames", 4.0);
      if (mg < 1 || mg > 64 || std::floor(mg) != mg) r.fail(rp + ".max_garbage_frames", "must be an integer in 1..64");
      rf.max_garbage_frames = static_cast<int>(mg);
      const YAML::Node kinds = r.child(rn, rp, "kinds", true);
      if (!kinds.IsSequence() || kinds.size() == 0)
        r.fail(rp + ".kinds", "expected a non-empty list of loss_burst, drive_reboot, garbage_frames");
      for (std::size_t i = 0; i < kinds.size(); ++i) {
        const std::string k = kinds[i].IsScalar() ? kinds[i].Scalar() : std::string{};
        if (k == "loss_burst") rf.loss_burst = true;
        else if (k == "drive_reboot") rf.drive_reboot = true;
        else if (k == "garbage_frames") rf.garbage_frames = true;
        else r.fail(rp + ".kinds[" + std::to_string(i) + "]", "'" + k + "': expected loss_burst, drive_reboot or garbage_frames");
      }
    }
  }
  if (const YAML::Node op = root["operator"]) {
    r.check_keys(op, "operator", {"resume_after_s", "recover_after_s"});
    auto after = [&](const char* key) {
      const double v = r.number(op, "operator", key, -1.0);
      if (v < 0 && v != -1.0) r.fail(std::string("operator.") + key, "must be >= 0 (omit the key: never)");
      return v;
    };
    s.operator_policy.resume_after_s = after("resume_after_s");
    s.operator_policy.recover_after_s = after("recover_after_s");
  }
  if (const YAML::Node ev = root["external_torques"]) {
    if (!ev.IsSequence()) r.fail("external_torques", "expected a list of {joint, torque_Nm, start_s, duration_s}");
    for (std::size_t i = 0; i < ev.size(); ++i) {
      const std::string ep = "external_torques[" + std::to_string(i) + "]";
      if (!ev[i].IsMap()) r.fail(ep, "expected {joint, torque_Nm, start_s, duration_s}");
      r.check_keys(ev[i], ep, {"joint", "torque_Nm", "start_s", "duration_s"});
      ExternalTorqueSpec e;
      const double joint = r.number(ev[i], ep, "joint");
      if (!(joint >= 0 && joint < dof) || std::floor(joint) != joint)
        r.fail(ep + ".joint", "must be a joint index in [0, " + std::to_string(dof - 1) + "] (0-based)");
      e.joint = static_cast<int>(joint);
      e.torque_Nm = r.number(ev[i], ep, "torque_Nm");
      e.start_s = r.number(ev[i], ep, "start_s");
      if (!(e.start_s >= 0)) r.fail(ep + ".start_s", "must be >= 0");
      e.duration_s = r.number(ev[i], ep, "duration_s");
      if (!(e.duration_s > 0)) r.fail(ep + ".duration_s", "must be > 0");
      s.external_torques.push_back(e);
    }
  }
  if (const YAML::Node in = root["interaction"]) {
    r.check_keys(in, "interaction",
                 {"observer_gain_per_s", "contact_threshold_Nm", "collision_threshold_Nm", "reaction",
                  "damping_Nms_per_rad", "stop_stiffness_Nm_per_rad", "reflex_gain"});
    InteractionSpec& it = s.interaction;
    it.enabled = true;
    it.observer_gain_per_s = r.vector(in, "interaction", "observer_gain_per_s", dof, false);
    it.contact_threshold_Nm = r.vector(in, "interaction", "contact_threshold_Nm", dof);
    it.collision_threshold_Nm = r.vector(in, "interaction", "collision_threshold_Nm", dof);
    it.damping_Nms_per_rad = r.vector(in, "interaction", "damping_Nms_per_rad", dof, false);
    it.stop_stiffness_Nm_per_rad = r.vector(in, "interaction", "stop_stiffness_Nm_per_rad", dof, false);
    it.reaction = r.text(in, "interaction", "reaction", std::string("none"));
    if (it.reaction != "none" && it.reaction != "stop" && it.reaction != "gravity" && it.reaction != "reflex")
      r.fail("interaction.reaction", "must be none, stop, gravity or reflex");
    it.reflex_gain = r.number(in, "interaction", "reflex_gain", 1.0);
    if (!(it.reflex_gain >= 0)) r.fail("interaction.reflex_gain", "must be >= 0");
    for (std::size_t i = 0; i < it.observer_gain_per_s.size(); ++i)
      if (!(it.observer_gain_per_s[i] > 0) || it.observer_gain_per_s[i] * s.period_s > 1)
        r.fail("interaction.observer_gain_per_s", "must be > 0 and at most 1 / control.period_s");
    for (std::size_t i = 0; i < it.contact_threshold_Nm.size(); ++i)
      if (!(it.contact_threshold_Nm[i] > 0) || !(it.contact_threshold_Nm[i] <= it.collision_threshold_Nm[i]))
        r.fail("interaction.contact_threshold_Nm", "must be > 0 and at most collision_threshold_Nm, joint by joint");
    for (const auto* v : {&it.damping_Nms_per_rad, &it.stop_stiffness_Nm_per_rad})
      for (double x : *v)
        if (!(x >= 0)) r.fail("interaction", "damping_Nms_per_rad and stop_stiffness_Nm_per_rad must be >= 0");
  }
  if (const YAML::Node ws = root["joint_walls"]) {
    if (!ws.IsSequence()) r.fail("joint_walls", "expected a list of {joint, position_rad, side, stiffness_Nm_per_rad, damping_Nms_per_rad}");
    for (std::size_t i = 0; i < ws.size(); ++i) {
      const std::string wp = "joint_walls[" + std::to_string(i) + "]";
      r.check_keys(ws[i], wp, {"joint", "position_rad", "side", "stiffness_Nm_per_rad", "damping_Nms_per_rad"});
      JointWallSpec w;
      const double joint = r.number(ws[i], wp, "joint");
      if (!(joint >= 0 && joint < dof) || std::floor(joint) != joint)
        r.fail(wp + ".joint", "must be a joint index in [0, " + std::to_string(dof - 1) + "] (0-based)");
      w.joint = static_cast<int>(joint);
      w.position_rad = r.number(ws[i], wp, "position_rad");
      const std::string side = r.text(ws[i], wp, "side");
      if (side != "upper" && side != "lower") r.fail(wp + ".side", "must be upper or lower");
      w.upper = side == "upper";
      w.stiffness_Nm_per_rad = r.number(ws[i], wp, "stiffness_Nm_per_rad");
      if (!(w.stiffness_Nm_per_rad > 0)) r.fail(wp + ".stiffness_Nm_per_rad", "must be > 0");
      w.damping_Nms_per_rad = r.number(ws[i], wp, "damping_Nms_per_rad", 0.0);
      if (!(w.damping_Nms_per_rad >= 0)) r.fail(wp + ".damping_Nms_per_rad", "must be >= 0");
      s.joint_walls.push_back(w);
    }
  }
  return s;
}

nlohmann::json to_json(const Scenario& s) {
  using nlohmann::json;
  json links = json::array();
  for (const auto& l : s.model.links) links.push_back({{"mass_kg", l.mass_kg}, {"length_m", l.length_m}});
  json plant = json::object();
  if (!s.plant.link_viscous_Nms_per_rad.empty()) plant["link_viscous_Nms_per_rad"] = s.plant.link_viscous_Nms_per_rad;
  if (!s.plant.motor_viscous_Nms_per_rad.empty()) plant["motor_viscous_Nms_per_rad"] = s.plant.motor_viscous_Nms_per_rad;
  plant["torque_limit_Nm"] = s.plant.torque_limit_Nm.empty() ? json(nullptr) : json(s.plant.torque_limit_Nm);
  {
    const PlantSpec& ps = s.plant;
    const std::pair<const char*, const std::vector<double>*> friction[] = {
        {"motor_coulomb_Nm", &ps.motor_coulomb_Nm},
        {"motor_stribeck_Nm", &ps.motor_stribeck_Nm},
        {"motor_stribeck_velocity_rad_s", &ps.motor_stribeck_velocity_rad_s},
        {"link_coulomb_Nm", &ps.link_coulomb_Nm},
        {"link_stribeck_Nm", &ps.link_stribeck_Nm},
        {"link_stribeck_velocity_rad_s", &ps.link_stribeck_velocity_rad_s}};
    for (const auto& [key, v] : friction)
      if (!v->empty()) plant[key] = *v;
    if (ps.has_friction()) plant["friction_smoothing_velocity_rad_s"] = ps.friction_smoothing_velocity_rad_s;
  }
  json traj = {{"type", s.trajectory.type}};
  if (s.trajectory.type == "sinusoid") {
    traj["offset_rad"] = s.trajectory.offset_rad;
    traj["amplitude_rad"] = s.trajectory.amplitude_rad;
    traj["frequency_rad_s"] = s.trajectory.frequency_rad_s;
    traj["phase_rad"] = s.trajectory.phase_rad;
  } else if (s.trajectory.type == "fourier") {
    traj["period_s"] = s.trajectory.period_s;
    traj["q0_rad"] = s.trajectory.q0_rad;
    traj["a"] = s.trajectory.fourier_a_rad_s;
    traj["b"] = s.trajectory.fourier_b_rad_s;
  } else {
    traj["start_rad"] = s.trajectory.start_rad;
    traj["goal_rad"] = s.trajectory.goal_rad;
    traj["start_s"] = s.trajectory.start_s;
    traj["move_duration_s"] = s.trajectory.move_duration_s;
  }
  if (s.trajectory.stream_period_s > 0)
    traj["stream"] = {{"period_s", s.trajectory.stream_period_s},
                      {"lookahead_samples", s.trajectory.stream_lookahead_samples}};
  const auto& c = s.controller;
  json ctl = {{"type", c.type}};
  if (c.type == "nonadaptive" || c.type == "adaptive")
    ctl.update({{"Lambda_l", c.Lambda_l}, {"Lambda_m", c.Lambda_m}, {"K_l", c.K_l}, {"K_m", c.K_m},
                {"epsilon", c.epsilon}, {"delta", c.delta}, {"k0", c.k0},
                {"k_integration", c.k_integration}});
  if (!c.Kp.empty()) ctl.update({{"Kp", c.Kp}, {"Kd", c.Kd}});
  if (c.type == "singular_perturbation") ctl["K_f_Nms_per_rad"] = c.K_f_Nms_per_rad;
  if (c.type == "motor_pd") ctl["gravity_gradient_bound_Nm_per_rad"] = c.gravity_gradient_bound_Nm_per_rad;
  if (c.type == "feedback_linearization")
    ctl.update({{"k0_per_s4", c.k0_per_s4}, {"k1_per_s3", c.k1_per_s3}, {"k2_per_s2", c.k2_per_s2},
                {"k3_per_s", c.k3_per_s}});
  if (c.type == "passivity_based")
    ctl.update({{"Lambda_per_s", c.Lambda_per_s}, {"Kv_link_Nms_per_rad", c.Kv_link_Nms_per_rad},
                {"Kv_motor_Nms_per_rad", c.Kv_motor_Nms_per_rad}});
  if (c.type == "torque_feedback")
    ctl.update({{"inertia_ratio", c.inertia_ratio}, {"Kp_Nm_per_rad", c.Kp_Nm_per_rad},
                {"Kd_Nms_per_rad", c.Kd_Nms_per_rad}, {"offset_gain_per_s", c.offset_gain_per_s},
                {"link_damping_s", c.link_damping_s}});
  if (c.type == "adaptive_passivity") {
    ctl.update({{"lead_corner_rad_s", c.lead_corner_rad_s}, {"spring_share", c.spring_share},
                {"cross_position_per_s", c.cross_position_per_s}, {"cross_lead", c.cross_lead},
                {"estimate_filter_rad_s", c.estimate_filter_rad_s},
                {"motor_bandwidth_rad_s", c.motor_bandwidth_rad_s},
                {"theta_hat0", c.theta_hat0_from_model ? json("model") : json(c.theta_hat0)}});
    // Absent when empty (the model's default Gamma; no projection box), as in the file.
    if (!c.adaptation_gain.empty()) ctl["adaptation_gain"] = c.adaptation_gain;
    if (!c.theta_min.empty()) ctl.update({{"theta_min", c.theta_min}, {"theta_max", c.theta_max}});
  }
  if (c.type == "torque_feedback" && !c.friction_observer_rad_s.empty())
    ctl["friction_observer_rad_s"] = c.friction_observer_rad_s;
  if (c.type == "joint_impedance") {
    ctl.update({{"stiffness_Nm_per_rad", c.stiffness_Nm_per_rad}, {"damping_Nms_per_rad", c.damping_Nms_per_rad},
                {"inertia_ratio", c.inertia_ratio}, {"wall_width_rad", c.wall_width_rad},
                {"wall_stiffness_Nm_per_rad", c.wall_stiffness_Nm_per_rad},
                {"wall_damping_Nms_per_rad", c.wall_damping_Nms_per_rad},
                {"velocity_damping_Nms_per_rad", c.velocity_damping_Nms_per_rad}});
    if (!c.lower_limit_rad.empty()) ctl.update({{"lower_limit_rad", c.lower_limit_rad}, {"upper_limit_rad", c.upper_limit_rad}});
    if (!c.velocity_limit_rad_s.empty()) ctl["velocity_limit_rad_s"] = c.velocity_limit_rad_s;
  }
  if (c.friction_compensation.enabled) {
    const FrictionCompensationSpec& f = c.friction_compensation;
    json fc = {{"smoothing_velocity_rad_s", f.smoothing_velocity_rad_s}};
    if (!f.motor_coulomb_Nm.empty()) fc["motor_coulomb_Nm"] = f.motor_coulomb_Nm;
    if (!f.motor_stribeck_Nm.empty()) fc["motor_stribeck_Nm"] = f.motor_stribeck_Nm;
    if (!f.motor_stribeck_velocity_rad_s.empty()) fc["motor_stribeck_velocity_rad_s"] = f.motor_stribeck_velocity_rad_s;
    if (!f.motor_viscous_Nms_per_rad.empty()) fc["motor_viscous_Nms_per_rad"] = f.motor_viscous_Nms_per_rad;
    ctl["friction_compensation"] = fc;
  }
  if (!c.theta_scale.empty())
    ctl["model_scale"] = {{"theta_scale", c.theta_scale}, {"J_scale", c.J_scale}, {"K_scale", c.K_scale}};
  if (c.type == "adaptive") {
    ctl["r"] = c.r;
    ctl["Gamma_theta"] = c.Gamma_theta;
    ctl["Gamma_J"] = c.Gamma_J;
    ctl["Gamma_K"] = c.Gamma_K;
    ctl["theta_hat0"] = c.theta_hat0_from_model ? json("model") : json(c.theta_hat0);
    ctl["J_hat0"] = c.J_hat0_from_model ? json("model") : json(c.J_hat0);
    ctl["K_hat0"] = c.K_hat0_from_model ? json("model") : json(c.K_hat0);
  }
  const auto& h = s.hardware;
  json hw = {{"link_velocity", h.link_velocity},
             {"motor_velocity", h.motor_velocity},
             {"estimator_bandwidth_rad_s", h.estimator_bandwidth_rad_s},
             {"bus_bitrate_bps", h.bus_bitrate_bps},
             {"bus_latency_us", h.bus_latency_us},
             {"bus_latency_jitter_us", h.bus_latency_jitter_us},
             {"bus_drop_probability", h.bus_drop_probability},
             {"seed", h.seed},
             {"watchdog_timeout_us", hardware_defaults::watchdog_timeout_us(h.watchdog_timeout_us, h.stale_after_s)},
             {"drive_protocol", h.drive_protocol},
             {"delay_compensation", h.delay_compensation},
             {"prediction_substeps", h.prediction_substeps},
             {"cia402_rated_torque_mNm", h.cia402_rated_torque_mNm},
             {"cia402_counts_per_rev", h.cia402_counts_per_rev},
             {"loop_torque_slew_Nm_per_s", h.loop_torque_slew_Nm_per_s},
             {"stale_after_s", h.stale_after_s},
             {"heartbeat_timeout_s", h.heartbeat_timeout_s},
             {"link_encoder_frames", h.link_encoder_frames},
             {"bus_data_bitrate_bps", h.bus_data_bitrate_bps}};
  if (!h.gear_ratio.empty()) hw["gear_ratio"] = h.gear_ratio;
  if (!h.link_encoder_counts_per_rev.empty()) hw["link_encoder_counts_per_rev"] = h.link_encoder_counts_per_rev;
  if (!h.link_encoder_noise_counts.empty()) hw["link_encoder_noise_counts"] = h.link_encoder_noise_counts;
  if (!h.loop_torque_limit_Nm.empty()) hw["loop_torque_limit_Nm"] = h.loop_torque_limit_Nm;
  if (h.link_age_ticks >= 0) hw["link_age_ticks"] = h.link_age_ticks;
  if (h.motor_age_ticks >= 0) hw["motor_age_ticks"] = h.motor_age_ticks;
  if (h.command_delay_us >= 0) hw["command_delay_us"] = h.command_delay_us;
  if (!h.max_deflection_rad.empty()) hw["max_deflection_rad"] = h.max_deflection_rad;
  if (!h.max_start_offset_rad.empty()) hw["max_start_offset_rad"] = h.max_start_offset_rad;
  if (h.start_blend_s > 0) hw["start_blend_s"] = h.start_blend_s;
  if (h.cia402_boot != "none") hw["cia402_boot"] = h.cia402_boot;
  if (!h.cia402_boot_bus.empty()) hw["cia402_boot_bus"] = h.cia402_boot_bus;
  if (!h.bus_of_joint.empty()) hw.update({{"bus_of_joint", h.bus_of_joint}, {"planner_bus", h.planner_bus}});
  const auto& f = s.faults;
  json faults = json::object();
  if (f.silence_at_s >= 0) faults.update({{"silence_at_s", f.silence_at_s}, {"silence_for_s", f.silence_for_s}});
  if (f.reboot_at_s >= 0) faults.update({{"reboot_drive", f.reboot_drive}, {"reboot_at_s", f.reboot_at_s}});
  if (f.glitch_at_s >= 0)
    faults.update({{"glitch_encoder", f.glitch_encoder}, {"glitch_at_s", f.glitch_at_s}, {"glitch_frames", f.glitch_frames}});
  if (f.malformed_at_s >= 0) faults["malformed_at_s"] = f.malformed_at_s;
  if (f.cia402_wrong_identity >= 0) faults["cia402_wrong_identity"] = f.cia402_wrong_identity;
  if (f.cia402_sdo_silent >= 0) faults["cia402_sdo_silent"] = f.cia402_sdo_silent;
  if (f.cia402_read_only_joint >= 0)
    faults["cia402_read_only"] = {{"joint", f.cia402_read_only_joint},
                                  {"index", f.cia402_read_only_index},
                                  {"subindex", f.cia402_read_only_subindex}};
  if (f.random.any()) {
    json kinds = json::array();
    if (f.random.loss_burst) kinds.push_back("loss_burst");
    if (f.random.drive_reboot) kinds.push_back("drive_reboot");
    if (f.random.garbage_frames) kinds.push_back("garbage_frames");
    faults["random"] = {{"seed", f.random.seed}, {"interval_s", {f.random.min_interval_s, f.random.max_interval_s}},
                        {"loss_burst_s", f.random.loss_burst_s}, {"kinds", kinds},
                        {"max_garbage_frames", f.random.max_garbage_frames}};
  }
  json op = json::object();
  if (s.operator_policy.resume_after_s >= 0) op["resume_after_s"] = s.operator_policy.resume_after_s;
  if (s.operator_policy.recover_after_s >= 0) op["recover_after_s"] = s.operator_policy.recover_after_s;
  json out{
      {"path", s.path},
      {"hardware", hw},
      {"name", s.name},
      {"description", s.description},
      {"duration_s", s.duration_s},
      {"divergence_threshold_rad", s.divergence_threshold_rad},
      {"control", {{"period_s", s.period_s}, {"plant_substeps", s.plant_substeps}}},
      {"model",
       {{"type", s.model.type},
        {"links", links},
        {"urdf", s.model.urdf},
        {"gravity_m_s2", s.model.gravity_m_s2},
        {"motor_inertia_kgm2", s.model.motor_inertia_kgm2},
        {"stiffness_Nm_per_rad", s.model.stiffness_Nm_per_rad}}},
      {"plant", plant},
      {"trajectory", traj},
      {"controller", ctl},
      {"initial_state",
       {{"ql_rad", s.initial.ql_rad},
        {"dql_rad_s", s.initial.dql_rad_s},
        {"qm_rad", s.initial.qm_rad},
        {"dqm_rad_s", s.initial.dqm_rad_s}}}};
  out["model"].erase(s.model.type == "serial_chain" ? "links" : "urdf");
  if (!s.external_torques.empty()) {
    json ev = json::array();
    for (const ExternalTorqueSpec& e : s.external_torques)
      ev.push_back({{"joint", e.joint}, {"torque_Nm", e.torque_Nm}, {"start_s", e.start_s}, {"duration_s", e.duration_s}});
    out["external_torques"] = ev;
  }
  if (s.interaction.enabled) {
    const InteractionSpec& it = s.interaction;
    json in = {{"contact_threshold_Nm", it.contact_threshold_Nm},
               {"collision_threshold_Nm", it.collision_threshold_Nm},
               {"reaction", it.reaction},
               {"reflex_gain", it.reflex_gain}};
    if (!it.observer_gain_per_s.empty()) in["observer_gain_per_s"] = it.observer_gain_per_s;
    if (!it.damping_Nms_per_rad.empty()) in["damping_Nms_per_rad"] = it.damping_Nms_per_rad;
    if (!it.stop_stiffness_Nm_per_rad.empty()) in["stop_stiffness_Nm_per_rad"] = it.stop_stiffness_Nm_per_rad;
    out["interaction"] = in;
  }
  if (!s.joint_walls.empty()) {
    json ws = json::array();
    for (const JointWallSpec& w : s.joint_walls)
      ws.push_back({{"joint", w.joint}, {"position_rad", w.position_rad}, {"side", w.upper ? "upper" : "lower"},
                    {"stiffness_Nm_per_rad", w.stiffness_Nm_per_rad}, {"damping_Nms_per_rad", w.damping_Nms_per_rad}});
    out["joint_walls"] = ws;
  }
  if (!faults.empty()) out["faults"] = faults;
  if (!op.empty()) out["operator"] = op;
  return out;
}

}  // namespace fj::sim
