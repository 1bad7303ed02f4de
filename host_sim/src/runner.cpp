#include "fj/sim/runner.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <stdexcept>

#include "runner_models.hpp"

namespace fj::sim {

std::size_t TraceTable::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) throw std::out_of_range("no trace column " + name);
  return static_cast<std::size_t>(it - columns.begin());
}

namespace {
ModelRunner g_serial_chain_runner = nullptr;  // set once at start-up by enable_serial_chains()
}  // namespace

void register_serial_chain_runner(ModelRunner runner) { g_serial_chain_runner = runner; }

RunResult simulate(const Scenario& sc, const ProgressFn& progress) {
  if (sc.model.type == "two_link_planar_arm") return detail::simulate_two_link(sc, progress);
  if (sc.model.type == "one_link_arm") {
#ifdef FJ_SIM_WITHOUT_ONE_LINK_AND_FLOAT
    throw ScenarioError(sc.name + ": model.type: one_link_arm is not built in (FJ_SIM_ONE_LINK_AND_FLOAT=OFF, "
                        "as in the host-asan preset)");
#else
    return detail::simulate_one_link(sc, progress);
#endif
  }
  if (sc.model.type == "serial_chain") {
    if (g_serial_chain_runner == nullptr)
      throw ScenarioError(sc.name + ": model.type: this tool runs no serial chains (fj-sim does)");
    return g_serial_chain_runner(sc, progress);
  }
  throw ScenarioError(sc.name + ": model.type: unknown model '" + sc.model.type + "'");
}
TrackingMetrics tracking_metrics(const TraceTable& tr, int joints, double period_s, double window_s) {
  // Metrics over the last window_s of the run (the whole run if shorter).
  const auto n = static_cast<std::size_t>(joints);
  const std::size_t rows = tr.rows();
  const double t_end = rows ? tr.at(rows - 1, 0) : 0.0;
  const double window_start = std::max(0.0, t_end - window_s + 0.5 * period_s);
  TrackingMetrics m;
  m.rms_error_rad.assign(n, 0.0);
  m.max_abs_error_rad.assign(n, 0.0);
  m.max_abs_torque_Nm.assign(n, 0.0);
  std::size_t count = 0;
  const std::size_t c_el = tr.column("el_1");
  const std::size_t c_tau = tr.column("tau_1");
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t j = 0; j < n; ++j)
      m.max_abs_torque_Nm[j] = std::max(m.max_abs_torque_Nm[j], std::fabs(tr.at(r, c_tau + j)));
    if (tr.at(r, 0) < window_start) continue;
    ++count;
    for (std::size_t j = 0; j < n; ++j) {
      const double e = tr.at(r, c_el + j);
      m.rms_error_rad[j] += e * e;
      m.max_abs_error_rad[j] = std::max(m.max_abs_error_rad[j], std::fabs(e));
    }
  }
  for (auto& val : m.rms_error_rad) val = count ? std::sqrt(val / static_cast<double>(count)) : 0.0;
  return m;
}

void write_trace_csv(const TraceTable& t, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot write");
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    std::fprintf(f, "%s%s", c ? "," : "", t.columns[c].c_str());
  std::fputc('\n', f);
  // Shortest round-trip decimal (std::to_chars): reads back to the same double, like %.17g,
  // at a fifth of printf's cost (printf was 45 % of a paper-case1 fj-sim run, measured with perf).
  const std::size_t n = t.columns.size();
  std::vector<char> row(n * 32 + 1);
  for (std::size_t r = 0; r < t.rows(); ++r) {
    char* p = row.data();
    char* const end = row.data() + row.size();
    for (std::size_t c = 0; c < n; ++c) {
      if (c) *p++ = ',';
      p = std::to_chars(p, end, t.data[r * n + c]).ptr;
    }
    *p++ = '\n';
    std::fwrite(row.data(), 1, static_cast<std::size_t>(p - row.data()), f);
  }
  if (std::fclose(f) != 0) throw std::runtime_error(path + ": write failed");
}

TraceTable read_trace_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  TraceTable t;
  std::string line;
  if (!std::getline(in, line) || line.empty()) throw std::runtime_error(path + ": no header line");
  for (std::size_t a = 0;;) {
    const std::size_t b = line.find(',', a);
    t.columns.push_back(line.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (t.columns.back().empty()) throw std::runtime_error(path + ": empty column name in the header");
    if (b == std::string::npos) break;
    a = b + 1;
  }
  std::size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    const char* p = line.c_str();
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(p, &end);
      const char want = c + 1 < t.columns.size() ? ',' : '\0';
      if (end == p || *end != want || errno == ERANGE)
        throw std::runtime_error(path + ":" + std::to_string(lineno) + ": expected " +
                                 std::to_string(t.columns.size()) + " numbers");
      t.data.push_back(v);
      p = end + (want ? 1 : 0);
    }
  }
  return t;
}

}  // namespace fj::sim
