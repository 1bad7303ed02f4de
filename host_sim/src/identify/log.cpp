#include "fj/sim/identify/log.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace fj::sim::identify {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::stringstream ss(line);
  while (std::getline(ss, field, ',')) {
    while (!field.empty() && (field.back() == '\r' || field.back() == ' ')) field.pop_back();
    while (!field.empty() && field.front() == ' ') field.erase(field.begin());
    out.push_back(field);
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

JointLog read_log_csv(const std::string& path, int joints, Eigen::Index min_samples) {
  std::ifstream in(path);
  if (!in) throw LogError(path + ": cannot open the log");
  std::string line;
  if (!std::getline(in, line)) throw LogError(path + ": empty file (expected a CSV header)");
  const std::vector<std::string> header = split(line);
  std::map<std::string, std::size_t> index;
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (!index.emplace(header[c], c).second) throw LogError(path + ": column '" + header[c] + "' appears twice");
  }
  auto column = [&](const std::string& name) {
    const auto it = index.find(name);
    if (it == index.end())
      throw LogError(path + ": no column '" + name + "' (a log needs t, ql_i, qm_i and tau_i for i = 1.." +
                     (joints > 0 ? std::to_string(joints) : std::string("N")) + ")");
    return it->second;
  };
  if (joints <= 0) {
    joints = 0;
    while (index.count("ql_" + std::to_string(joints + 1)) != 0) ++joints;
    if (joints == 0) throw LogError(path + ": no column 'ql_1' (a log needs t, ql_i, qm_i and tau_i)");
  } else if (index.count("ql_" + std::to_string(joints + 1)) != 0) {
    throw LogError(path + ": has a column ql_" + std::to_string(joints + 1) + " but the robot has " +
                   std::to_string(joints) + " joints");
  }
  std::vector<std::size_t> cols{column("t")};
  for (const char* base : {"ql_", "qm_", "tau_"})
    for (int i = 1; i <= joints; ++i) cols.push_back(column(base + std::to_string(i)));

  std::vector<double> data;
  std::size_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> f = split(line);
    if (f.size() < header.size())
      throw LogError(path + ": row " + std::to_string(row) + " has " + std::to_string(f.size()) +
                     " fields, the header " + std::to_string(header.size()));
    for (std::size_t c : cols) {
      const std::string& s = f[c];
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size())
        throw LogError(path + ": row " + std::to_string(row) + ", column '" + header[c] + "': '" + s +
                       "' is not a number");
      if (!std::isfinite(v))
        throw LogError(path + ": row " + std::to_string(row) + ", column '" + header[c] + "': " + s +
                       " (not finite)");
      data.push_back(v);
    }
  }
  const Eigen::Index n = static_cast<Eigen::Index>(data.size() / cols.size());
  if (n < min_samples)
    throw LogError(path + ": too short: " + std::to_string(n) + " samples, at least " +
                   std::to_string(min_samples) + " needed");
  const Eigen::Index width = static_cast<Eigen::Index>(cols.size());
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> m(data.data(), n, width);
  JointLog log;
  log.t_s = m.col(0);
  log.ql_rad = m.middleCols(1, joints);
  log.qm_rad = m.middleCols(1 + joints, joints);
  log.tau_Nm = m.middleCols(1 + 2 * joints, joints);
  for (Eigen::Index k = 1; k < n; ++k) {
    if (!(log.t_s(k) > log.t_s(k - 1)))
      throw LogError(path + ": time not strictly increasing at data row " + std::to_string(k + 1) + " (t = " +
                     std::to_string(log.t_s(k)) + " s after " + std::to_string(log.t_s(k - 1)) + " s)");
  }
  const double dt = log.period_s();
  for (Eigen::Index k = 1; k < n; ++k) {
    const double step = log.t_s(k) - log.t_s(k - 1);
    if (std::abs(step - dt) > 0.01 * dt)
      throw LogError(path + ": not uniformly sampled: step " + std::to_string(step) + " s at data row " +
                     std::to_string(k + 1) + ", mean step " + std::to_string(dt) +
                     " s (the zero-phase filter needs a fixed rate; resample the log)");
  }
  return log;
}

}  // namespace fj::sim::identify
