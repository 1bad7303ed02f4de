#pragma once
// A position log for identification: time, link and motor positions and the commanded torque
// per joint, read from a CSV whose header names the columns `t`, `ql_i`, `qm_i`, `tau_i`
// (i = 1..N, the columns of fj-sim's and fj-hil's trace.csv; others are ignored). Positions in
// rad at the joint (after the gear), torque in N m at the joint. Host only.
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

namespace fj::sim::identify {

// A log that cannot be used: the message names the file, the row or column and what is wrong.
class LogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JointLog {
  Eigen::VectorXd t_s;       // strictly increasing, uniformly spaced (within 1 % of the mean step)
  Eigen::MatrixXd ql_rad;    // samples x joints
  Eigen::MatrixXd qm_rad;
  Eigen::MatrixXd tau_Nm;

  int joints() const { return static_cast<int>(ql_rad.cols()); }
  Eigen::Index samples() const { return t_s.size(); }
  double period_s() const { return samples() > 1 ? (t_s(samples() - 1) - t_s(0)) / double(samples() - 1) : 0.0; }
};

// Reads `joints` joints' columns (every column ql_1.. present when joints = 0). Throws LogError
// on: a missing file, a missing or duplicated column, a row with too few fields or a field
// that is not a number, a non-finite value in a used column, time not strictly increasing or
// not uniformly sampled, and fewer than `min_samples` rows.
JointLog read_log_csv(const std::string& path, int joints = 0, Eigen::Index min_samples = 200);

}  // namespace fj::sim::identify
