#pragma once
// What fj-identify writes (host only): model.json, the consistent URDF and a scenario fragment.
#include <string>

#include <nlohmann/json.hpp>

#include "fj/sim/identify/consistent_fit.hpp"
#include "fj/sim/identify/identify.hpp"

namespace fj::sim::identify {

// Every per-joint key as a list (null where not identified), `<key>_std` beside it and
// `<key>_not_identified` (the reason, null where identified); the base parameters with their
// combinations, the condition number, the residuals, the filter and the consistent fit.
nlohmann::json model_json(const IdentifyResult& r, const ConsistentFit& fit, const IdentifyOptions& o);

// The prior URDF with each moving link's <inertial> replaced by `fit`'s (centre of mass as the
// origin, inertia about it), and the inertials of links merged into a moving link (fixed
// joints below it) removed, since the fitted inertial holds them. Throws std::runtime_error.
void write_consistent_urdf(const std::string& prior_urdf, const ChainDescription& prior, const ConsistentFit& fit,
                           const std::string& out_path);

// model (urdf: robot.urdf beside the fragment, K, J, gravity), plant (motor friction) and
// controller.friction_compensation sections, YAML. A key some joint has not identified is left
// out, with a comment naming the joint and the reason.
std::string scenario_fragment(const IdentifyResult& r, const IdentifyOptions& o);

// `template_yaml` (a whole scenario) with its model and plant keys replaced by the identified
// ones, model.urdf set to `urdf_path` and, for a law with a friction feed-forward, the
// controller's friction_compensation. Throws std::runtime_error when a needed key is not
// identified.
std::string scenario_from_template(const std::string& template_yaml, const IdentifyResult& r,
                                   const IdentifyOptions& o, const std::string& urdf_path);

}  // namespace fj::sim::identify
