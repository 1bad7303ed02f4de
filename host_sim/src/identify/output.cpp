#include "fj/sim/identify/output.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>

#include <tinyxml.h>
#include <yaml-cpp/yaml.h>

namespace fj::sim::identify {
namespace {

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void put(nlohmann::json& j, const std::string& key, const std::vector<Estimate>& e) {
  nlohmann::json v = nlohmann::json::array(), s = nlohmann::json::array(), why = nlohmann::json::array();
  for (const Estimate& x : e) {
    v.push_back(x.identified ? nlohmann::json(x.value) : nlohmann::json(nullptr));
    s.push_back(number_or_null(x.std));
    why.push_back(x.identified ? nlohmann::json(nullptr) : nlohmann::json(x.reason));
  }
  j[key] = v;
  j[key + "_std"] = s;
  j[key + "_not_identified"] = why;
}

std::vector<double> to_vec(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// "[a, b, c]" when every joint is identified, else empty and `why` names the first that is not.
std::string flow_list(const std::vector<Estimate>& e, std::string& why) {
  std::string s = "[";
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (!e[i].identified) {
      why = "joint " + std::to_string(i + 1) + " not identified: " + e[i].reason;
      return {};
    }
    s += (i ? ", " : "") + g17(e[i].value);
  }
  return s + "]";
}

}  // namespace

nlohmann::json model_json(const IdentifyResult& r, const ConsistentFit& fit, const IdentifyOptions& o) {
  nlohmann::json j;
  j["joints"] = r.joints;
  put(j, "stiffness_Nm_per_rad", r.stiffness_Nm_per_rad);
  put(j, "motor_inertia_kgm2", r.motor_inertia_kgm2);
  put(j, "motor_coulomb_friction_Nm", r.motor_coulomb_friction_Nm);
  put(j, "motor_viscous_friction_Nms_per_rad", r.motor_viscous_friction_Nms_per_rad);
  if (o.link_friction) {
    put(j, "link_coulomb_friction_Nm", r.link_coulomb_friction_Nm);
    put(j, "link_viscous_friction_Nms_per_rad", r.link_viscous_friction_Nms_per_rad);
  }
  nlohmann::json base = nlohmann::json::array();
  for (int k = 0; k < r.base.count(); ++k) {
    const Estimate& e = r.base_parameters[static_cast<std::size_t>(k)];
    nlohmann::json b{{"name", r.base_names[static_cast<std::size_t>(k)]},
                     {"value", e.identified ? nlohmann::json(e.value) : nlohmann::json(nullptr)},
                     {"std", number_or_null(e.std)}};
    if (!e.identified) b["not_identified"] = e.reason;
    b["least_squares_value"] = e.value;  // what the consistent fit was given, whatever its std
    nlohmann::json comb = nlohmann::json::object();
    comb[r.base_names[static_cast<std::size_t>(k)]] = 1.0;
    for (std::size_t l = 0; l < r.base.dependent.size(); ++l) {
      const double c = r.base.beta(k, static_cast<Eigen::Index>(l));
      if (std::abs(c) > 1e-12) comb["theta[" + std::to_string(r.base.dependent[l]) + "]"] = c;
    }
    b["combination"] = comb;
    base.push_back(b);
  }
  j["base_parameters"] = base;
  j["base_parameter_layout"] =
      "theta[10 i + c]: link i's m, m c_x, m c_y, m c_z, Ixx, Ixy, Ixz, Iyy, Iyz, Izz (about the link origin, in its frame)";
  j["condition_number"] = number_or_null(r.condition_number);
  j["residuals"] = {{"link_rms_Nm", to_vec(r.link_residual_rms_Nm)},
                    {"motor_rms_Nm", to_vec(r.motor_residual_rms_Nm)},
                    {"tau_rms_Nm", to_vec(r.tau_rms_Nm)}};
  j["deflection_rms_counts"] = to_vec(r.deflection_rms_counts);
  j["filter"] = {{"cutoff_hz", o.cutoff_hz},
                 {"kind", "2nd-order Butterworth, forward and backward (zero phase, -6 dB at the cut-off)"},
                 {"edge_samples_dropped", r.edge_samples},
                 {"decimation", r.decimation},
                 {"sample_period_s", r.sample_period_s},
                 {"samples_used", r.rows_used}};
  j["torque_delay_s"] = o.torque_delay_s;
  j["torque_zero_order_hold"] = o.torque_zero_order_hold;
  j["gravity_m_s2"] = o.gravity_m_s2;
  j["consistent_fit"] = {{"converged", fit.converged},
                         {"status", fit.status},
                         {"reason", fit.reason},
                         {"boundary_links", fit.boundary_links},
                         {"min_eigenvalue_over_trace", fit.min_eigenvalue_over_trace},
                         {"max_base_error_std", fit.max_base_error_std},
                         {"report", fit.report}};
  return j;
}

void write_consistent_urdf(const std::string& prior_urdf, const ChainDescription& prior, const ConsistentFit& fit,
                           const std::string& out_path) {
  TiXmlDocument doc;
  if (!doc.LoadFile(prior_urdf.c_str())) throw std::runtime_error(prior_urdf + ": cannot read as XML");
  TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) throw std::runtime_error(prior_urdf + ": no <robot> element");
  std::map<std::string, TiXmlElement*> links;
  std::map<std::string, std::pair<std::string, bool>> parent;  // child -> (parent, moving joint)
  for (TiXmlElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link"))
    if (const char* n = e->Attribute("name")) links[n] = e;
  for (TiXmlElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    const TiXmlElement* p = e->FirstChildElement("parent");
    const TiXmlElement* c = e->FirstChildElement("child");
    const char* type = e->Attribute("type");
    if (p && c && p->Attribute("link") && c->Attribute("link"))
      parent[c->Attribute("link")] = {p->Attribute("link"), type == nullptr || std::string(type) != "fixed"};
  }
  std::map<std::string, int> moving;
  for (int i = 0; i < prior.dof(); ++i) moving[prior.link_names[static_cast<std::size_t>(i)]] = i;
  // A link below a moving joint that is not itself moved: merged into the link it hangs from.
  const std::function<bool(const std::string&)> below_moving = [&](const std::string& l) {
    const auto it = parent.find(l);
    if (it == parent.end()) return false;
    return it->second.second || below_moving(it->second.first);
  };
  for (auto& [name, el] : links) {
    const auto m = moving.find(name);
    if (m == moving.end()) {
      if (below_moving(name))
        while (TiXmlElement* in = el->FirstChildElement("inertial")) el->RemoveChild(in);
      continue;
    }
    const Vec<double, spatial::kBodyParams>& p = fit.link_params[static_cast<std::size_t>(m->second)];
    const double mass = p(0);
    const Eigen::Vector3d c = p.segment<3>(1) / mass;
    Eigen::Matrix3d Io;
    Io << p(4), p(5), p(6), p(5), p(7), p(8), p(6), p(8), p(9);
    const Eigen::Matrix3d Ic = Io - mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    while (TiXmlElement* in = el->FirstChildElement("inertial")) el->RemoveChild(in);
    TiXmlElement inertial("inertial");
    TiXmlElement origin("origin");
    origin.SetAttribute("xyz", g17(c(0)) + " " + g17(c(1)) + " " + g17(c(2)));
    origin.SetAttribute("rpy", "0 0 0");
    TiXmlElement me("mass");
    me.SetAttribute("value", g17(mass));
    TiXmlElement ie("inertia");
    ie.SetAttribute("ixx", g17(Ic(0, 0)));
    ie.SetAttribute("ixy", g17(Ic(0, 1)));
    ie.SetAttribute("ixz", g17(Ic(0, 2)));
    ie.SetAttribute("iyy", g17(Ic(1, 1)));
    ie.SetAttribute("iyz", g17(Ic(1, 2)));
    ie.SetAttribute("izz", g17(Ic(2, 2)));
    inertial.InsertEndChild(origin);
    inertial.InsertEndChild(me);
    inertial.InsertEndChild(ie);
    if (TiXmlNode* first = el->FirstChild())
      el->InsertBeforeChild(first, inertial);
    else
      el->InsertEndChild(inertial);
  }
  doc.InsertBeforeChild(doc.RootElement(),
                        TiXmlComment(" inertials identified by fj-identify: physically consistent (log-Cholesky fit), "
                                     "base parameters those of model.json "));
  if (!doc.SaveFile(out_path.c_str())) throw std::runtime_error(out_path + ": cannot write");
}

std::string scenario_fragment(const IdentifyResult& r, const IdentifyOptions& o) {
  std::ostringstream s;
  s << "# Identified by fj-identify (model.json beside this file has the standard deviations).\n"
       "# Merge these sections into a scenario; model.urdf is resolved beside the scenario file.\n";
  std::string why;
  s << "model:\n  type: serial_chain\n  urdf: robot.urdf\n  gravity_m_s2: " << g17(o.gravity_m_s2) << "\n";
  for (const auto& [key, e] : {std::pair{"motor_inertia_kgm2", &r.motor_inertia_kgm2},
                               std::pair{"stiffness_Nm_per_rad", &r.stiffness_Nm_per_rad}}) {
    const std::string l = flow_list(*e, why);
    s << (l.empty() ? "  # " + std::string(key) + " left out: " + why + "\n" : "  " + std::string(key) + ": " + l + "\n");
  }
  std::ostringstream fr;
  for (const auto& [key, e] : {std::pair{"motor_coulomb_Nm", &r.motor_coulomb_friction_Nm},
                               std::pair{"motor_viscous_Nms_per_rad", &r.motor_viscous_friction_Nms_per_rad}}) {
    const std::string l = flow_list(*e, why);
    fr << (l.empty() ? "  # " + std::string(key) + " left out: " + why + "\n" : "  " + std::string(key) + ": " + l + "\n");
  }
  s << "plant:\n" << fr.str() << "  friction_smoothing_velocity_rad_s: " << g17(o.smoothing_velocity_rad_s) << "\n";
  s << "controller:  # the motor friction feed-forward (laws other than nonadaptive and adaptive)\n"
       "  friction_compensation:\n";
  std::string body = fr.str();
  std::string indented;
  for (std::size_t a = 0; a < body.size();) {
    const std::size_t e = body.find('\n', a);
    indented += "  " + body.substr(a, e - a + 1);
    a = e + 1;
  }
  s << indented << "    smoothing_velocity_rad_s: " << g17(o.smoothing_velocity_rad_s) << "\n";
  return s.str();
}

std::string scenario_from_template(const std::string& template_yaml, const IdentifyResult& r,
                                   const IdentifyOptions& o, const std::string& urdf_path) {
  YAML::Node root = YAML::Load(template_yaml);
  if (!root.IsMap()) throw std::runtime_error("scenario template: not a YAML mapping");
  auto values = [](const std::vector<Estimate>& e, const char* key) {
    std::vector<double> v;
    for (std::size_t i = 0; i < e.size(); ++i) {
      if (!e[i].identified)
        throw std::runtime_error(std::string(key) + ": joint " + std::to_string(i + 1) +
                                 " not identified (" + e[i].reason + ")");
      v.push_back(e[i].value);
    }
    return v;
  };
  auto friction = [&](YAML::Node n, const char* coulomb_key) {
    for (const auto& [key, e] : {std::pair{coulomb_key, &r.motor_coulomb_friction_Nm},
                                 std::pair{"motor_viscous_Nms_per_rad", &r.motor_viscous_friction_Nms_per_rad}}) {
      bool all = true;
      for (const Estimate& x : *e) all = all && x.identified;
      if (all) n[key] = values(*e, key);
      else n.remove(key);
    }
  };
  YAML::Node model = root["model"];
  model["type"] = "serial_chain";
  model["urdf"] = urdf_path;
  model.remove("links");
  model["gravity_m_s2"] = o.gravity_m_s2;
  model["motor_inertia_kgm2"] = values(r.motor_inertia_kgm2, "motor_inertia_kgm2");
  model["stiffness_Nm_per_rad"] = values(r.stiffness_Nm_per_rad, "stiffness_Nm_per_rad");
  YAML::Node plant = root["plant"];
  for (const char* k : {"motor_coulomb_Nm", "motor_stribeck_Nm", "motor_stribeck_velocity_rad_s"}) plant.remove(k);
  friction(plant, "motor_coulomb_Nm");
  if (root["controller"] && root["controller"]["type"]) {
    const std::string type = root["controller"]["type"].as<std::string>();
    if (type != "nonadaptive" && type != "adaptive") {
      YAML::Node fc;
      friction(fc, "motor_coulomb_Nm");
      fc["smoothing_velocity_rad_s"] = o.smoothing_velocity_rad_s;
      root["controller"]["friction_compensation"] = fc;
    }
  }
  YAML::Emitter out;
  out.SetSeqFormat(YAML::Flow);
  out << root;
  return std::string("# written by fj-identify from a template: model and friction identified\n") + out.c_str() + "\n";
}

}  // namespace fj::sim::identify
