#pragma once
// The time a reference is sampled at, in one of two forms:
//   - exact: whole loop periods since the run's start, with the period in nanoseconds (what the
//     firmware loop passes). Nothing is rounded, so a reference keeps its resolution at any run
//     length: a float second resolves 0.5 ms after 68 minutes, an exact time never decays;
//   - seconds, as a T (tools, tests, short spans): implicit from a T.
// Exact times give the references what they need without a large T: a periodic reference its
// phase in cycles as a wrapped 64-bit fraction (phase_fraction), a rest-to-rest move the time
// since its own start (seconds_after), a streamed one its sample index and the fraction within
// it (index_and_fraction). Integer arithmetic only (no double on a float target).
#include <bit>
#include <cmath>
#include <cstdint>

#include "fj/hal/tick.hpp"

namespace fj {

namespace run_time_detail {

struct U128 {
  std::uint64_t hi;
  std::uint64_t lo;
};

constexpr U128 mul_64x64(std::uint64_t a, std::uint64_t b) {
  const std::uint64_t a0 = a & 0xFFFFFFFFu, a1 = a >> 32;
  const std::uint64_t b0 = b & 0xFFFFFFFFu, b1 = b >> 32;
  const std::uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
  const std::uint64_t mid = (p00 >> 32) + (p01 & 0xFFFFFFFFu) + (p10 & 0xFFFFFFFFu);
  return {p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32), (mid << 32) | (p00 & 0xFFFFFFFFu)};
}

// (x >> s) mod 2^64 for 0 <= s < 128, rounded to nearest.
constexpr std::uint64_t shift_right_rounded(U128 x, int s) {
  if (s <= 0) return -s < 64 ? x.lo << -s : 0;
  if (s >= 128) return 0;
  // Add half an output unit, with carry.
  const int h = s - 1;
  const std::uint64_t add_lo = h < 64 ? (std::uint64_t{1} << h) : 0;
  const std::uint64_t add_hi = h >= 64 ? (std::uint64_t{1} << (h - 64)) : 0;
  const std::uint64_t lo = x.lo + add_lo;
  const std::uint64_t hi = x.hi + add_hi + (lo < x.lo ? 1 : 0);
  if (s >= 64) return hi >> (s - 64);
  return (lo >> s) | (hi << (64 - s));
}

// 2^96 / (2 pi 1e9), rounded: cycles per tick per (rad/s * ns) in units of 2^-64 cycles, with
// 32 fractional bits (relative error 4e-20).
inline constexpr std::uint64_t kCyclesPerRadNsQ96 = 12609553696233175933ull;

}  // namespace run_time_detail

// The phase a frequency of w rad/s advances per loop period of period_ns, in cycles as a 64-bit
// fraction (2^64 = one cycle), wrapped: a phase accumulator's increment. Negative w wraps to
// its two's complement. Exact to far below one unit (2^-64 of a cycle per tick: 1e10 ticks,
// 116 days at 1 kHz, drift by less than 3.4e-9 rad): a float w's 24-bit mantissa is multiplied
// out in integers.
inline std::uint64_t phase_step_q64(float w_rad_s, std::uint32_t period_ns) {
  if (!std::isfinite(w_rad_s) || w_rad_s == 0.0F) return 0;
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(w_rad_s);
  const int biased = static_cast<int>((bits >> 23) & 0xFFu);
  std::uint64_t m = bits & 0x7FFFFFu;
  int e = -149;  // subnormal
  if (biased != 0) {
    m |= 0x800000u;
    e = biased - 150;
  }
  // |w| = m 2^e; step = m period_ns K_q 2^(e - 32).
  const run_time_detail::U128 p =
      run_time_detail::mul_64x64(m * period_ns, run_time_detail::kCyclesPerRadNsQ96);
  const std::uint64_t step = run_time_detail::shift_right_rounded(p, 32 - e);
  return (bits >> 31) != 0 ? ~step + 1 : step;
}

inline std::uint64_t phase_step_q64(double w_rad_s, std::uint32_t period_ns) {
  // The float part of w exactly, the remainder (6e-8 of w at most) in double: exact to far
  // below one unit too.
  if (!std::isfinite(w_rad_s) || !(w_rad_s < 3.0e38 && w_rad_s > -3.0e38)) return 0;
  const auto w_hi = static_cast<float>(w_rad_s);
  const double w_lo = w_rad_s - static_cast<double>(w_hi);
  constexpr double kUnitsPerRadNs = 2935890503.2820013;  // 2^64 / (2 pi 1e9)
  const double lo_units = w_lo * static_cast<double>(period_ns) * kUnitsPerRadNs;
  return phase_step_q64(w_hi, period_ns) + static_cast<std::uint64_t>(static_cast<std::int64_t>(std::nearbyint(lo_units)));
}

// A phase fraction (2^64 = one cycle) as an angle in [-pi, pi): float takes its top 32 bits (an
// int to float conversion is one instruction on the M4F; 1.5e-9 rad steps, far below float's
// 2.4e-7 near pi), double all 64.
inline float phase_angle_rad(std::uint64_t fraction, float) {
  constexpr float kRadPerUnit = 1.4629180792671596e-9F;  // 2 pi / 2^32
  return static_cast<float>(static_cast<std::int32_t>(static_cast<std::uint32_t>(fraction >> 32))) *
         kRadPerUnit;
}
inline double phase_angle_rad(std::uint64_t fraction, double) {
  constexpr double kRadPerUnit = 3.4061215800865545e-19;  // 2 pi / 2^64
  return static_cast<double>(static_cast<std::int64_t>(fraction)) * kRadPerUnit;
}

template <class T>
class RunTime {
 public:
  // Seconds (implicit: a tool or a test passes a time as a number).
  constexpr RunTime(T seconds = T(0)) : seconds_(seconds) {}  // NOLINT(google-explicit-constructor)

  // Exact: `ticks` whole periods of `period_ns` since the run's start. period_ns > 0.
  static constexpr RunTime of_ticks(Tick ticks, std::uint32_t period_ns) {
    RunTime t;
    t.ticks_ = ticks;
    t.period_ns_ = period_ns;
    return t;
  }

  constexpr bool exact() const { return period_ns_ != 0; }
  constexpr Tick ticks() const { return ticks_; }
  constexpr std::uint32_t period_ns() const { return period_ns_; }
  bool finite() const { return exact() || std::isfinite(seconds_); }

  // The time as a T: exact times lose resolution here as they grow (a float holds 24 bits), so
  // the references use the forms below. For telemetry and short spans.
  T seconds() const {
    if (!exact()) return seconds_;
    const std::uint64_t ns = ticks_ * period_ns_;
    return static_cast<T>(ns / kNsPerS) + static_cast<T>(ns % kNsPerS) * T(1e-9);
  }

  // t - start_s, at full resolution near start_s at any run length (whole seconds subtract
  // exactly: a float holds every whole second below 2^24 s, 194 days), coarser far from it.
  T seconds_after(T start_s) const {
    if (!exact()) return seconds_ - start_s;
    const std::uint64_t ns = ticks_ * period_ns_;
    return (static_cast<T>(ns / kNsPerS) - start_s) + static_cast<T>(ns % kNsPerS) * T(1e-9);
  }

  // The phase of w rad/s at this time, in cycles as a wrapped 64-bit fraction. Exact times only.
  std::uint64_t phase_fraction(T w_rad_s) const { return ticks_ * phase_step_q64(w_rad_s, period_ns_); }

  // Exact times only: the index k of the sample period h_ns that holds this time, minus
  // `delay_samples`, and the fraction of that period elapsed (t = (k + delay + u) h). A time
  // before the delay has elapsed has index below 0.
  struct IndexFraction {
    std::int64_t index;
    T fraction;
  };
  IndexFraction index_and_fraction(std::uint64_t h_ns, int delay_samples) const {
    const std::uint64_t ns = ticks_ * period_ns_;
    const auto k = static_cast<std::int64_t>(ns / h_ns);
    return {k - delay_samples, static_cast<T>(ns % h_ns) / static_cast<T>(h_ns)};
  }

 private:
  static constexpr std::uint64_t kNsPerS = 1000000000ull;
  Tick ticks_ = 0;
  std::uint32_t period_ns_ = 0;  // 0: seconds_ holds the time
  T seconds_ = T(0);
};

// A period in seconds as whole nanoseconds (rounded), or 0 when it is not positive, not
// finite, or above 4.29 s. A loop's hardware timer counts whole ticks of its clock: a period is
// a whole number of nanoseconds, which float holds to 0.06 ns at 1 ms.
template <class T>
std::uint32_t whole_period_ns(T period_s) {
  const T ns = period_s * T(1e9);
  if (!(ns >= T(0.5)) || !(ns < T(4294967295.0))) return 0;
  return static_cast<std::uint32_t>(ns + T(0.5));
}

}  // namespace fj
