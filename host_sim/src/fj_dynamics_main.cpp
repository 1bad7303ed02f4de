// fj-dynamics: the rigid-body dynamics of a serial arm from a URDF at one state, as one JSON
// object on stdout, for checking a URDF (docs/robots.md):
//   fj-dynamics --robot FILE.urdf --q Q1,..,QN --dq D1,..,DN [--v V1,..,VN --a A1,..,AN]
// prints M (rows), Cdq = C(q, dq) dq, g; with --v and --a also tau = M a + C(q, dq) v + g and
// Ytheta = Y_base(q, dq, v, a) theta_base (the base-parameter regressor, Gautier's method, times
// the base parameters), plus the number of base parameters; `theta` is the full parameter
// vector (per link: m, m c, the inertia about the link origin: xx, xy, xz, yy, yz, zz). Units: rad, m, s, N m, N.
// Errors (bad file, wrong vector length, a value that is not a finite number, a link whose
// inertial is not physically consistent unless --allow-inconsistent) give one line on stderr and
// exit status 2; with --allow-inconsistent each inconsistent link is one warning line on stderr.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fj/sim/robots/base_parameters.hpp"
#include "fj/sim/robots/chain_description.hpp"

namespace {

template <int N>
fj::Vec<double, N> to_vec(const std::vector<double>& v, const char* name) {
  if (static_cast<int>(v.size()) != N)
    throw std::runtime_error(std::string("--") + name + ": " + std::to_string(v.size()) + " values for " +
                             std::to_string(N) + " joints");
  fj::Vec<double, N> out;
  for (int i = 0; i < N; ++i) {
    if (!std::isfinite(v[static_cast<std::size_t>(i)]))
      throw std::runtime_error(std::string("--") + name + ": value " + std::to_string(i + 1) + " is not finite");
    out(i) = v[static_cast<std::size_t>(i)];
  }
  return out;
}

template <class V>
std::vector<double> to_list(const V& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fj-dynamics: M, C(q, dq) dq and g of a serial arm from a URDF, as JSON"};
  std::string robot;
  std::vector<double> q, dq, v, a;
  bool allow_inconsistent = false;
  app.add_option("--robot", robot, "URDF file of a serial arm (1 to 7 moving joints)")->required();
  app.add_flag("--allow-inconsistent", allow_inconsistent,
               "load links whose inertial is not physically consistent (warned on stderr), to inspect a CAD export");
  app.add_option("--q", q, "joint positions [rad or m], comma-separated")->required()->delimiter(',');
  app.add_option("--dq", dq, "joint velocities [rad/s or m/s]")->required()->delimiter(',');
  auto* ov = app.add_option("--v", v, "reference velocities for tau and Ytheta")->delimiter(',');
  auto* oa = app.add_option("--a", a, "reference accelerations for tau and Ytheta")->delimiter(',');
  ov->needs(oa);
  oa->needs(ov);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "fj-dynamics: %s\n", e.what());
    return 2;
  }
  try {
    const fj::sim::ChainDescription d = fj::sim::load_urdf_chain(robot, {.allow_inconsistent = allow_inconsistent});
    for (const std::string& w : d.warnings) std::fprintf(stderr, "fj-dynamics: warning: %s: %s\n", robot.c_str(), w.c_str());
    nlohmann::json out = fj::sim::with_chain(d, [&](const auto& chain) {
      constexpr int N = std::decay_t<decltype(chain)>::kDof;
      const auto qv = to_vec<N>(q, "q");
      const auto dqv = to_vec<N>(dq, "dq");
      nlohmann::json j;
      j["robot"] = d.name;
      j["joints"] = d.joint_names;
      const auto M = chain.inertia(qv);
      std::vector<std::vector<double>> rows;
      for (int i = 0; i < N; ++i) rows.push_back(to_list(fj::Vec<double, N>(M.row(i).transpose())));
      j["M"] = rows;
      const auto g = chain.gravity(qv);
      j["Cdq"] = to_list(fj::Vec<double, N>(chain.bias(qv, dqv) - g));
      j["g"] = to_list(g);
      j["theta"] = to_list(chain.theta);  // per link: m, m c (3), inertia about the link origin (6)
      if (!v.empty()) {
        const auto vv = to_vec<N>(v, "v");
        const auto av = to_vec<N>(a, "a");
        j["tau"] = to_list(fj::Vec<double, N>(M * av + chain.coriolis(qv, dqv) * vv + g));
        const fj::sim::BaseParameters base = fj::sim::base_parameters(chain);
        const Eigen::MatrixXd Yb = base.base_regressor(chain.regressor(qv, dqv, vv, av));
        const Eigen::VectorXd y_theta = Yb * base.base_theta(chain.theta);
        j["Ytheta"] = std::vector<double>(y_theta.data(), y_theta.data() + y_theta.size());
        j["base_parameters"] = base.count();
      }
      return j;
    });
    std::cout << out.dump(1) << '\n';
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fj-dynamics: %s\n", e.what());
    return 2;
  }
  return 0;
}
