// _flexjoint: the compiled half of the `flexjoint` Python package (host_sim/python/flexjoint/).
// The same library calls as the tools, numpy in and out:
//   Robot.from_urdf(path)          fj-dynamics: M, C, g, the regressor, the base parameters
//   simulate_text(yaml, origin,..) fj-sim: the trace as one float64 array per column + summary
//   sweep_trials(...)              fj-sweep: the rows of the trials asked for
// Errors are Python exceptions carrying the tool's message: ValueError for a bad scenario,
// URDF or argument (the tools exit 2 on these), RuntimeError otherwise.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "fj/sim/robots/base_parameters.hpp"
#include "fj/sim/robots/chain_description.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/serial_chains.hpp"
#include "fj/sim/sweep.hpp"

namespace py = pybind11;

namespace {

// JSON to Python objects through the json module: exact for doubles (nlohmann dumps the shortest
// representation that reads back to the same double).
py::object to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

nlohmann::json from_python(const py::object& o) {
  return nlohmann::json::parse(py::module_::import("json").attr("dumps")(o).cast<std::string>());
}

template <int N>
fj::Vec<double, N> vec(const Eigen::VectorXd& v, const char* name) {
  if (v.size() != N)
    throw std::invalid_argument(std::string(name) + ": " + std::to_string(v.size()) + " values for " +
                                std::to_string(N) + " joints");
  for (Eigen::Index i = 0; i < N; ++i)
    if (!std::isfinite(v(i)))
      throw std::invalid_argument(std::string(name) + ": value " + std::to_string(i + 1) + " is not finite");
  return v;
}

class Robot {
  // f(chain, std::integral_constant<int, N>) on the fixed-size chain of this robot.
  template <class F>
  auto on_chain(F&& f) const {
    return fj::sim::with_chain(d_, [&](const auto& chain) {
      constexpr int N = std::decay_t<decltype(chain)>::kDof;
      return f(chain, std::integral_constant<int, N>{});
    });
  }

 public:
  explicit Robot(fj::sim::ChainDescription d) : d_(std::move(d)) {
    fj::sim::with_chain(d_, [&](const auto& chain) {  // the base parameters once: a QR of 40 states
      const fj::sim::BaseParameters b = fj::sim::base_parameters(chain);
      base_ = b;
      theta_ = Eigen::VectorXd(chain.theta);
      return 0;
    });
  }
  static Robot from_urdf(const std::string& path, bool allow_inconsistent) {
    try {
      return Robot(fj::sim::load_urdf_chain(path, {.allow_inconsistent = allow_inconsistent}));
    } catch (const std::runtime_error& e) {  // a bad file: what fj-dynamics exits 2 on
      throw std::invalid_argument(e.what());
    }
  }

  int dof() const { return d_.dof(); }
  const std::string& name() const { return d_.name; }
  const std::vector<std::string>& joint_names() const { return d_.joint_names; }
  const std::vector<std::string>& warnings() const { return d_.warnings; }
  const Eigen::VectorXd& theta() const { return theta_; }

  Eigen::MatrixXd mass_matrix(const Eigen::VectorXd& q) const {
    return on_chain([&](const auto& c, auto n) { return Eigen::MatrixXd(c.inertia(vec<decltype(n)::value>(q, "q"))); });
  }
  Eigen::MatrixXd coriolis(const Eigen::VectorXd& q, const Eigen::VectorXd& dq) const {
    return on_chain([&](const auto& c, auto n) {
      return Eigen::MatrixXd(c.coriolis(vec<decltype(n)::value>(q, "q"), vec<decltype(n)::value>(dq, "dq")));
    });
  }
  Eigen::VectorXd gravity(const Eigen::VectorXd& q) const {
    return on_chain([&](const auto& c, auto n) { return Eigen::VectorXd(c.gravity(vec<decltype(n)::value>(q, "q"))); });
  }
  // tau = M(q) a + C(q, dq) v + g(q)
  Eigen::VectorXd inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                                   const Eigen::VectorXd& v, const Eigen::VectorXd& a) const {
    return on_chain([&](const auto& c, auto n) {
      const auto qv = vec<decltype(n)::value>(q, "q");
      const auto dqv = vec<decltype(n)::value>(dq, "dq");
      return Eigen::VectorXd(c.inertia(qv) * vec<decltype(n)::value>(a, "a") + c.coriolis(qv, dqv) * vec<decltype(n)::value>(v, "v") +
                             c.gravity(qv));
    });
  }
  // Y(q, dq, v, a), N x 10N: inverse_dynamics = Y theta.
  Eigen::MatrixXd regressor(const Eigen::VectorXd& q, const Eigen::VectorXd& dq, const Eigen::VectorXd& v,
                            const Eigen::VectorXd& a) const {
    return on_chain([&](const auto& c, auto n) {
      return Eigen::MatrixXd(c.regressor(vec<decltype(n)::value>(q, "q"), vec<decltype(n)::value>(dq, "dq"), vec<decltype(n)::value>(v, "v"), vec<decltype(n)::value>(a, "a")));
    });
  }
  Eigen::MatrixXd base_regressor(const Eigen::VectorXd& q, const Eigen::VectorXd& dq, const Eigen::VectorXd& v,
                                 const Eigen::VectorXd& a) const {
    return base_.base_regressor(regressor(q, dq, v, a));
  }
  py::dict base_parameters() const {
    py::dict d;
    d["count"] = base_.count();
    d["independent"] = base_.independent;
    d["dependent"] = base_.dependent;
    d["beta"] = base_.beta;
    d["theta_base"] = Eigen::VectorXd(base_.base_theta(theta_));
    d["smallest_kept"] = base_.smallest_kept;
    d["largest_dropped"] = base_.largest_dropped;
    return d;
  }

 private:
  fj::sim::ChainDescription d_;
  fj::sim::BaseParameters base_;
  Eigen::VectorXd theta_;
};

// The trace as {column: float64 array}, in the order of trace.csv.
py::dict trace_columns(const fj::sim::TraceTable& t) {
  py::dict out;
  const std::size_t rows = t.rows();
  const std::size_t cols = t.columns.size();
  for (std::size_t c = 0; c < cols; ++c) {
    py::array_t<double> a(static_cast<py::ssize_t>(rows));
    auto m = a.mutable_unchecked<1>();
    for (std::size_t r = 0; r < rows; ++r) m(static_cast<py::ssize_t>(r)) = t.data[r * cols + c];
    out[py::str(t.columns[c])] = std::move(a);
  }
  return out;
}

// fj-sim on a scenario given as YAML (or JSON) text; the same overrides as its options.
py::tuple simulate_text(const std::string& text, const std::string& origin, const std::string& controller,
                        const std::string& robot, const std::string& path, double duration_s,
                        const std::string& scalar, std::size_t trace_every, double window_s) {
  fj::sim::Scenario sc = fj::sim::parse_scenario(text, origin, controller, robot);
  if (duration_s > 0) sc.duration_s = duration_s;
  if (!path.empty()) sc.path = path;
  if (!scalar.empty()) sc.scalar = scalar;
  if (trace_every == 0) throw std::invalid_argument("trace_every: must be at least 1");
  sc.trace_every = trace_every;
  sc.window_s = window_s;
  fj::sim::RunResult r;
  {
    py::gil_scoped_release unlocked;  // a long run does not hold other Python threads
    r = fj::sim::simulate(sc);
  }
  nlohmann::json summary = r.summary;
  summary["summary_version"] = 1;
  summary["params"] = fj::sim::to_json(sc);
  return py::make_tuple(trace_columns(r.trace), to_python(summary), trace_columns(r.windows));
}

// fj-sweep's configuration from a dict of SweepConfig's fields (the defaults are fj-sweep's).
fj::sim::SweepConfig sweep_config(const py::dict& config) {
  const nlohmann::json j = from_python(config);
  fj::sim::SweepConfig cfg;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    if (k == "controllers") cfg.controllers = it->get<std::vector<std::string>>();
    else if (k == "trajectories") cfg.trajectories = it->get<std::vector<std::string>>();
    else if (k == "mismatch_levels") cfg.mismatch_levels = it->get<std::vector<double>>();
    else if (k == "trials_per_cell") cfg.trials_per_cell = it->get<int>();
    else if (k == "duration_s") cfg.duration_s = it->get<double>();
    else if (k == "seed") cfg.seed = it->get<std::uint64_t>();
    else if (k == "counts_per_rev_choices") cfg.counts_per_rev_choices = it->get<std::vector<double>>();
    else if (k == "latency_us_choices") cfg.latency_us_choices = it->get<std::vector<double>>();
    else if (k == "drop_probability_choices") cfg.drop_probability_choices = it->get<std::vector<double>>();
    else if (k == "settle_s") cfg.settle_s = it->get<double>();
    else if (k == "fail_error_rad") cfg.fail_error_rad = it->get<double>();
    else throw std::invalid_argument("sweep: unknown option '" + k + "'");
  }
  const auto& known = fj::sim::controller_types();
  for (const std::string& c : cfg.controllers)
    if (std::find(known.begin(), known.end(), c) == known.end())
      throw std::invalid_argument("sweep: unknown controller '" + c + "'");
  if (cfg.trials_per_cell < 1) throw std::invalid_argument("sweep: trials_per_cell must be at least 1");
  if (!(cfg.duration_s > 0)) throw std::invalid_argument("sweep: duration_s must be > 0");
  return cfg;
}

std::size_t sweep_trial_count(const py::dict& config) { return fj::sim::make_trials(sweep_config(config)).size(); }

// The trials of the given indices, each as its fj-sweep results row.
py::list sweep_trials(const py::dict& config, const std::vector<std::size_t>& indices) {
  const fj::sim::SweepConfig cfg = sweep_config(config);
  const std::vector<fj::sim::Trial> trials = fj::sim::make_trials(cfg);
  for (std::size_t i : indices)
    if (i >= trials.size())
      throw std::invalid_argument("sweep: trial " + std::to_string(i) + " of " + std::to_string(trials.size()));
  std::vector<nlohmann::json> rows;
  {
    py::gil_scoped_release unlocked;
    for (std::size_t i : indices) rows.push_back(fj::sim::run_trial(cfg, trials[i]));
  }
  py::list out;
  for (const nlohmann::json& r : rows) out.append(to_python(r));
  return out;
}

}  // namespace

PYBIND11_MODULE(_flexjoint, m) {
  m.doc() = "flexjoint's simulator, URDF dynamics and controller sweep (the fj-* tools' library)";
  fj::sim::enable_serial_chains();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const fj::sim::ScenarioError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const nlohmann::json::exception& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<Robot>(m, "Robot")
      .def_static("from_urdf", &Robot::from_urdf, py::arg("path"), py::arg("allow_inconsistent") = false,
                  "a serial arm (1 to 7 moving joints) from a URDF, as fj-dynamics loads it")
      .def_property_readonly("dof", &Robot::dof)
      .def_property_readonly("name", &Robot::name)
      .def_property_readonly("joint_names", &Robot::joint_names)
      .def_property_readonly("warnings", &Robot::warnings)
      .def_property_readonly("theta", &Robot::theta,
                             "per link: m, m c (3), the inertia about the link origin: xx, xy, xz, yy, yz, zz")
      .def("mass_matrix", &Robot::mass_matrix, py::arg("q"))
      .def("coriolis", &Robot::coriolis, py::arg("q"), py::arg("dq"), "C(q, dq): C dq is the Coriolis term")
      .def("gravity", &Robot::gravity, py::arg("q"))
      .def("inverse_dynamics", &Robot::inverse_dynamics, py::arg("q"), py::arg("dq"), py::arg("v"), py::arg("a"),
           "M(q) a + C(q, dq) v + g(q)")
      .def("regressor", &Robot::regressor, py::arg("q"), py::arg("dq"), py::arg("v"), py::arg("a"),
           "Y(q, dq, v, a), N x 10N, with inverse_dynamics = Y theta")
      .def("base_regressor", &Robot::base_regressor, py::arg("q"), py::arg("dq"), py::arg("v"), py::arg("a"))
      .def("base_parameters", &Robot::base_parameters,
           "Gautier's base parameters: independent and dependent columns, beta, theta_base");

  m.def("simulate_text", &simulate_text, py::arg("text"), py::arg("origin"), py::arg("controller") = "",
        py::arg("robot") = "", py::arg("path") = "", py::arg("duration_s") = 0.0, py::arg("scalar") = "",
        py::arg("trace_every") = 1, py::arg("window_s") = 0.0);
  m.def("resolve_scenario_path", &fj::sim::resolve_scenario_path, py::arg("name_or_path"));
  m.def("controller_types", &fj::sim::controller_types);
  m.def("sweep_trials", &sweep_trials, py::arg("config"), py::arg("indices"));
  m.def("sweep_trial_count", &sweep_trial_count, py::arg("config"));
}
