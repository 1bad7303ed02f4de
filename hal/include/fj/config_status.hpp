#pragma once
// Result of validating a configuration struct (gains, physical parameters, trajectories).
// Validation runs once, at construction; the tick path only reads the stored result.
#include <cstdint>

namespace fj {

// Stable numbers: these appear in logs and summary files.
enum class ConfigError : std::uint8_t {
  kOk = 0,
  kNonFinite = 1,           // a NaN or infinity where a finite number is required
  kNotPositive = 2,         // a scalar that must be > 0 is not (epsilon, period, mass, ...)
  kNotPositiveDefinite = 3, // a gain matrix that must be symmetric positive definite is not
  kZero = 4,                // a value that must be nonzero is zero (the paper's delta)
  kOutOfRange = 5,          // a value outside its documented range
};

constexpr const char* describe(ConfigError e) {
  switch (e) {
    case ConfigError::kOk: return "ok";
    case ConfigError::kNonFinite: return "not finite";
    case ConfigError::kNotPositive: return "must be > 0";
    case ConfigError::kNotPositiveDefinite: return "must be symmetric positive definite";
    case ConfigError::kZero: return "must be nonzero";
    case ConfigError::kOutOfRange: return "out of range";
  }
  return "unknown";
}

struct ConfigStatus {
  ConfigError error = ConfigError::kOk;
  const char* field = "";  // static string naming the offending field, e.g. "gains.K_m"

  constexpr bool ok() const { return error == ConfigError::kOk; }
};

}  // namespace fj
