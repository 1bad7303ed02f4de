// fj-identify: the link base parameters, joint stiffness, motor inertia and motor friction of an
// elastic-joint arm from a position log (docs/identification.md).
//   fj-identify --robot ARM.urdf --log LOG.csv --out DIR
//   fj-identify --robot ARM.urdf --candump RUN.log [--drive-protocol cia402|cansimple] --out DIR
// writes DIR/model.json, DIR/robot.urdf (physically consistent, base parameters those of the
// estimate) and DIR/scenario_fragment.yaml (and DIR/scenario.yaml from --scenario-template).
// A log or robot that cannot be used: a message on stderr and exit status 2.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#ifdef FJ_IDENTIFY_CANDUMP
#include "fj/sim/identify/candump.hpp"
#endif
#include "fj/sim/identify/consistent_fit.hpp"
#include "fj/sim/identify/identify.hpp"
#include "fj/sim/identify/log.hpp"
#include "fj/sim/identify/output.hpp"
#include "fj/sim/robots/chain_description.hpp"

namespace {

void print_row(const char* name, const std::vector<fj::sim::identify::Estimate>& e) {
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (e[i].identified)
      std::printf("  %-36s joint %zu: %.6g +- %.2g\n", name, i + 1, e[i].value, e[i].std);
    else
      std::printf("  %-36s joint %zu: not identified: %s\n", name, i + 1, e[i].reason.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  namespace id = fj::sim::identify;
  CLI::App app{"fj-identify: identify an elastic-joint arm from a position log"};
  std::string robot_path, log_path, out_dir, template_path;
  id::IdentifyOptions o;
  bool allow_inconsistent = false;
  app.add_option("--robot", robot_path, "URDF of the arm (its inertials are the prior)")->required();
  std::string candump_path;
  double candump_gear = 100, candump_motor_cpr = 131072, candump_rated_mNm = 0;
  auto* log_opt = app.add_option("--log", log_path, "CSV log with columns t, ql_i, qm_i, tau_i (fj-sim's trace.csv)");
  auto* dump_opt = app.add_option("--candump", candump_path,
                                  "a candump -L log of a CiA 402 or CANSimple run instead of --log (docs/identification.md)");
  log_opt->excludes(dump_opt);
  std::string candump_protocol = "cia402";
  app.add_option("--drive-protocol", candump_protocol, "--candump: the drives' protocol, cia402 or cansimple (odrive, the scenario's name, too; default cia402)")
      ->check(CLI::IsMember({"cia402", "cansimple", "odrive"}));
  app.add_option("--gear-ratio", candump_gear, "--candump: motor rev per joint rev (default 100)");
  app.add_option("--motor-counts-per-rev", candump_motor_cpr, "--candump: the drives' encoder counts per motor rev (default 131072)");
  app.add_option("--rated-torque-mNm", candump_rated_mNm, "--candump cia402: the drives' rated torque 0x6076, motor side [mN m]");
  app.add_option("--out", out_dir, "output directory (created)")->required();
  app.add_option("--cutoff-hz", o.cutoff_hz, "zero-phase low-pass cut-off [Hz] (default 10)");
  app.add_option("--torque-delay-s", o.torque_delay_s, "transport delay of the commanded torque [s] (default 0)");
  app.add_option("--gravity-m-s2", o.gravity_m_s2, "gravity along -z of the URDF's base frame (default 9.81)");
  app.add_option("--max-relative-std", o.max_relative_std, "a parameter whose std exceeds this fraction of it is not identified (default 0.05)");
  app.add_option("--min-deflection-counts", o.min_deflection_counts, "K is not identified below this rms spring deflection (default 20 link-encoder counts)");
  app.add_option("--link-counts-per-rev", o.link_counts_per_rev, "link encoder resolution (default 131072)");
  app.add_option("--min-motor-velocity-rad-s", o.min_motor_velocity_rad_s, "motor rows slower than this are left out (default 0.05)");
  app.add_option("--friction-smoothing-velocity-rad-s", o.smoothing_velocity_rad_s, "v_e of the Coulomb term tanh(v / v_e) (default 1e-3, the plant's)");
  bool no_hold = false;
  app.add_flag("--no-torque-hold", no_hold, "the logged torque is not held to the next sample (by default it is: half a sample of delay)");
  app.add_flag("--link-friction", o.link_friction, "estimate link-side Coulomb and viscous friction too");
  app.add_option("--scenario-template", template_path, "a scenario to write DIR/scenario.yaml from, with the identified model");
  app.add_flag("--allow-inconsistent", allow_inconsistent, "accept a prior URDF whose inertials are physically inconsistent");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "fj-identify: " << e.what() << "\n";
    return 2;
  }
  o.torque_zero_order_hold = !no_hold;
  if (log_path.empty() == candump_path.empty()) {
    std::cerr << "fj-identify: give --log FILE.csv or --candump FILE.log\n";
    return 2;
  }
  try {
    fj::sim::UrdfLoadOptions lo;
    lo.allow_inconsistent = allow_inconsistent;
    const fj::sim::ChainDescription robot = fj::sim::load_urdf_chain(robot_path, lo);
    id::JointLog log;
    if (!candump_path.empty()) {
#ifdef FJ_IDENTIFY_CANDUMP
      const bool cansimple = candump_protocol != "cia402";
      if (!cansimple && !(candump_rated_mNm >= 1 && candump_rated_mNm < 4.3e9))
        throw std::runtime_error("--candump of a CiA 402 run needs --rated-torque-mNm (the drives' 0x6076)");
      if (!(candump_motor_cpr >= 1 && candump_motor_cpr < 4.3e9) || !(candump_gear > 0 && std::isfinite(candump_gear)))
        throw std::runtime_error("--candump needs a positive --gear-ratio and --motor-counts-per-rev");
      log = id::read_candump(candump_path, id::CandumpLayout::firmware_path(
                                               robot.dof(), candump_gear, static_cast<std::uint32_t>(candump_motor_cpr),
                                               static_cast<std::uint32_t>(cansimple ? 0 : candump_rated_mNm),
                                               static_cast<std::uint32_t>(o.link_counts_per_rev),
                                               cansimple ? id::CandumpProtocol::kCanSimple : id::CandumpProtocol::kCia402));
      log_path = candump_path;
#else
      throw std::runtime_error("--candump: this build has no candump reader (fj_hil, which needs SocketCAN headers)");
#endif
    } else {
      log = id::read_log_csv(log_path, robot.dof());
    }
    const id::IdentifyResult r = id::identify(robot, log, o);
    const id::ConsistentFit fit = id::fit_consistent_inertials(robot, r);
    std::filesystem::create_directories(out_dir);
    const std::filesystem::path dir(out_dir);
    std::ofstream((dir / "model.json").string()) << id::model_json(r, fit, o).dump(2) << "\n";
    id::write_consistent_urdf(robot_path, robot, fit, (dir / "robot.urdf").string());
    std::ofstream((dir / "scenario_fragment.yaml").string()) << id::scenario_fragment(r, o);
    if (!template_path.empty()) {
      std::ifstream in(template_path);
      if (!in) throw std::runtime_error(template_path + ": cannot open the scenario template");
      std::stringstream ss;
      ss << in.rdbuf();
      std::ofstream((dir / "scenario.yaml").string())
          << id::scenario_from_template(ss.str(), r, o,
                                        std::filesystem::absolute(dir / "robot.urdf").lexically_normal().string());
    }
    std::printf("fj-identify: %s, %d joints, %lld samples used (cut-off %.3g Hz, %lld edge samples dropped, every %d-th kept)\n",
                log_path.c_str(), r.joints, static_cast<long long>(r.rows_used), o.cutoff_hz,
                static_cast<long long>(r.edge_samples), r.decimation);
    print_row("stiffness_Nm_per_rad", r.stiffness_Nm_per_rad);
    print_row("motor_inertia_kgm2", r.motor_inertia_kgm2);
    print_row("motor_coulomb_friction_Nm", r.motor_coulomb_friction_Nm);
    print_row("motor_viscous_friction_Nms_per_rad", r.motor_viscous_friction_Nms_per_rad);
    if (o.link_friction) {
      print_row("link_coulomb_friction_Nm", r.link_coulomb_friction_Nm);
      print_row("link_viscous_friction_Nms_per_rad", r.link_viscous_friction_Nms_per_rad);
    }
    int identified = 0;
    for (const auto& e : r.base_parameters) identified += e.identified ? 1 : 0;
    std::printf("  base parameters: %d, %d identified; condition number %.3g\n", r.base.count(), identified,
                r.condition_number);
    std::printf("  consistent URDF: base parameters within %.2g std of the estimate (%s)\n", fit.max_base_error_std,
                fit.converged ? "converged" : fit.reason.c_str());
    std::printf("  wrote %s/{model.json, robot.urdf, scenario_fragment.yaml%s}\n", out_dir.c_str(),
                template_path.empty() ? "" : ", scenario.yaml");
  } catch (const id::LogError& e) {
    std::cerr << "fj-identify: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fj-identify: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
