#pragma once
// What the paper's laws measure (link and motor positions and velocities, nothing else) and
// what they command.
#include <cstdint>

#include "fj/math/checks.hpp"
#include "fj/math/types.hpp"

namespace fj {

template <class T, int N>
struct JointMeasurement {
  Vec<T, N> ql_rad = Vec<T, N>::Zero();
  Vec<T, N> dql_rad_s = Vec<T, N>::Zero();
  Vec<T, N> qm_rad = Vec<T, N>::Zero();
  Vec<T, N> dqm_rad_s = Vec<T, N>::Zero();

  bool finite() const {
    return all_finite(ql_rad) && all_finite(dql_rad_s) && all_finite(qm_rad) &&
           all_finite(dqm_rad_s);
  }
};

// Why a step produced no (or a zero) command. Stable numbers.
enum class StepFault : std::uint8_t {
  kNone = 0,
  kInvalidConfig = 1,          // the controller was built from invalid gains; it never commands
  kNonFiniteMeasurement = 2,   // input rejected; states untouched; zero torque
  kNonFiniteCommand = 3,       // the law produced NaN/inf; states untouched; zero torque
};

constexpr const char* describe(StepFault f) {
  switch (f) {
    case StepFault::kNone: return "none";
    case StepFault::kInvalidConfig: return "invalid configuration";
    case StepFault::kNonFiniteMeasurement: return "non-finite measurement";
    case StepFault::kNonFiniteCommand: return "non-finite command";
  }
  return "unknown";
}

template <class T, int N>
struct TorqueCommand {
  Vec<T, N> tau_Nm = Vec<T, N>::Zero();
  StepFault fault = StepFault::kNone;
};

}  // namespace fj
