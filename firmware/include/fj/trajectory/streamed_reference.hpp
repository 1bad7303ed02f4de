#pragma once
// A reference streamed at run time: waypoints (one position per joint, index k = time k h on the
// sender's clock, h the stream's period, e.g. 10 ms) become a reference whose first four
// derivatives are continuous, for the laws that need q_ld up to q_ld''''.
//
// The curve is a uniform quintic B-spline, which is C^4 for any control points, so no waypoint
// sequence (late, lost, held) can make the reference jump in position or in any of its four
// derivatives. The control points come from the waypoints by a 5-tap prefilter,
//   c_i = a0 p_i + a1 (p_{i-1} + p_{i+1}) + a2 (p_{i-2} + p_{i+2}),
//   a0 = 73/40, a1 = -7/15, a2 = 13/240,
// chosen so that the B-spline reproduces sampled polynomials of degree <= 5 (its frequency
// response times the sampled B-spline's is 1 + O(w^6)): the error to the sampled signal is
// O(h^6) (about 1e-12 rad for the paper's sinusoid at h = 10 ms; tests/unit/streamed_reference_test.cpp).
//
// Delay: sample(t) is the curve at x = t / h - lookahead_samples. A segment x in [j, j + 1)
// needs waypoints j - 4 .. j + 5, so lookahead_samples >= 5 (a waypoint that arrives in its own
// period); the default 6 leaves one period for transport. The delay is lookahead_samples * h.
//
// sample() is called with non-decreasing t (the loop's run time). Waypoints are taken in index
// order into a ring of Capacity samples:
//   - index <= the newest received: duplicate or out of order, rejected, counted;
//   - index already filled by a hold (see below): late, rejected, counted;
//   - index more than one past the newest: the gap is filled by linear interpolation to it,
//     the filled samples counted;
//   - index Capacity or more past the oldest waypoint the curve still needs (the sender is too
//     far ahead), or a non-finite position: rejected, counted.
// When the curve needs a waypoint that has not come, the newest one is held (repeated): the
// reference comes to rest smoothly. After hold_limit_samples held in a row, starved() is true:
// the loop's cue to stop safely. Before any waypoint the reference is zero and starved(). The
// curve before the first waypoint continues the first two in a straight line (so a stream that
// starts in motion starts the reference in motion, not with a violent C^4 launch from rest:
// measured, the paper's sinusoid launched from rest asked up to 1000 N m of the laws that use
// q_ld''''); a sender should therefore send its first two waypoints before the reference is
// first used. With one waypoint only, the curve before it is that waypoint at rest.
// Statically sized; no heap; no exceptions; bounded time.
#include <array>
#include <cmath>
#include <cstdint>

#include "fj/config_status.hpp"
#include "fj/math/checks.hpp"
#include "fj/math/types.hpp"
#include "fj/trajectory/run_time.hpp"
#include "fj/trajectory/trajectory_sample.hpp"

namespace fj {

enum class WaypointResult : std::uint8_t {
  kAccepted = 0,
  kDuplicate = 1,   // index <= the newest received (a repeat, or out of order)
  kLate = 2,        // its period was already used, held at the previous waypoint
  kTooEarly = 3,    // beyond the ring: the sender is ahead of the reference by > Capacity
  kNonFinite = 4,
};

struct StreamCounters {
  std::uint32_t accepted = 0;
  std::uint32_t duplicate = 0;
  std::uint32_t late = 0;
  std::uint32_t too_early = 0;
  std::uint32_t non_finite = 0;
  std::uint32_t gap_filled = 0;  // samples filled by interpolation across a gap
  std::uint32_t held = 0;        // samples filled by holding the newest waypoint
};

template <class T>
struct StreamOptions {
  T sample_period_s = T(0.01);
  int lookahead_samples = 6;
  int hold_limit_samples = 10;  // starved() after this many held samples in a row

  ConfigStatus validate() const {
    if (!(sample_period_s > T(0)) || !std::isfinite(sample_period_s))
      return {ConfigError::kNotPositive, "stream.sample_period_s"};
    if (lookahead_samples < 5 || lookahead_samples > 16)
      return {ConfigError::kOutOfRange, "stream.lookahead_samples"};
    if (hold_limit_samples < 1) return {ConfigError::kOutOfRange, "stream.hold_limit_samples"};
    return {};
  }
};

template <class T, int N, int Capacity = 32>
class StreamedReference {
  static_assert(Capacity >= 16, "the curve needs 10 waypoints at once plus room to arrive early");

 public:
  explicit StreamedReference(const StreamOptions<T>& options)
      : opt_(options), sample_period_ns_(whole_period_ns(options.sample_period_s)) {
    config_ = options.validate();
  }

  ConfigStatus config_status() const { return config_; }
  const StreamCounters& counters() const { return counters_; }
  T delay_s() const { return static_cast<T>(opt_.lookahead_samples) * opt_.sample_period_s; }
  bool starved() const {
    return !have_ || held_in_row_ >= static_cast<std::uint32_t>(opt_.hold_limit_samples);
  }

  // Forget the stream (a new run).
  void reset() {
    have_ = false;
    first_ = newest_ = newest_received_ = oldest_needed_ = 0;
    held_in_row_ = 0;
    counters_ = {};
  }

  WaypointResult push(std::uint32_t index, const Vec<T, N>& q_rad) {
    if (!all_finite(q_rad)) return reject(WaypointResult::kNonFinite, counters_.non_finite);
    if (!have_) {
      have_ = true;
      first_ = newest_ = newest_received_ = oldest_needed_ = index;
      at(index) = q_rad;
      ++counters_.accepted;
      return WaypointResult::kAccepted;
    }
    if (index <= newest_received_) return reject(WaypointResult::kDuplicate, counters_.duplicate);
    if (index <= newest_) return reject(WaypointResult::kLate, counters_.late);
    // The ring must still hold the oldest waypoint the curve needs (j - 4 of the latest sample()).
    if (index - oldest_needed_ >= static_cast<std::uint32_t>(Capacity))
      return reject(WaypointResult::kTooEarly, counters_.too_early);
    const Vec<T, N> from = at(newest_);
    const std::uint32_t steps = index - newest_;
    for (std::uint32_t s = 1; s < steps; ++s) {
      at(newest_ + s) = from + (q_rad - from) * (static_cast<T>(s) / static_cast<T>(steps));
      ++counters_.gap_filled;
    }
    at(index) = q_rad;
    newest_ = newest_received_ = index;
    held_in_row_ = 0;
    ++counters_.accepted;
    return WaypointResult::kAccepted;
  }

  // The reference at controller time t (the sender's index k is at t = k h). Not const: a
  // period the curve needs and no waypoint covers is filled by holding the newest one. At an
  // exact run time the segment index and the fraction within it are integer arithmetic on the
  // nanoseconds (h as whole nanoseconds), so the sender's clock and this curve's stay locked at
  // any run length; at a time in seconds, x = t / h in T.
  TrajectorySample<T, N> sample(const RunTime<T>& t) {
    TrajectorySample<T, N> out;
    if (!have_) return out;
    long long j = 0;
    T u = T(0);
    if (t.exact() && sample_period_ns_ != 0) {
      const auto at = t.index_and_fraction(sample_period_ns_, opt_.lookahead_samples);
      if (!(at.index > -1000000000LL && at.index < 1000000000LL)) return out;  // beyond 1e9 periods
      j = at.index;
      u = at.fraction;
    } else {
      const T x = t.seconds() / opt_.sample_period_s - static_cast<T>(opt_.lookahead_samples);
      const T jf = std::floor(x);
      if (!(jf > T(-1e9) && jf < T(1e9))) return out;  // NaN time, or beyond 1e9 periods
      u = x - jf;
      j = static_cast<std::int32_t>(jf);  // a hardware conversion on the M4F
    }
    if (j - 4 > static_cast<long long>(oldest_needed_)) oldest_needed_ = static_cast<std::uint32_t>(j - 4);
    // Control points c_{j-2} .. c_{j+3} need waypoints j-4 .. j+5.
    if (j + 5 > static_cast<long long>(newest_)) hold_until(static_cast<std::uint32_t>(j + 5));
    std::array<Vec<T, N>, 10> p;
    for (int m = 0; m < 10; ++m) p[static_cast<std::size_t>(m)] = waypoint(j - 4 + m);
    std::array<Vec<T, N>, 6> c;
    for (int r = 0; r < 6; ++r) {
      const std::size_t i = static_cast<std::size_t>(r + 2);  // c_{j-2+r} is centred on p[r+2]
      c[static_cast<std::size_t>(r)] = T(kA0) * p[i] + T(kA1) * (p[i - 1] + p[i + 1]) +
                                       T(kA2) * (p[i - 2] + p[i + 2]);
    }
    // d^m/dx^m of each basis weight at u, m = 0..4, then d/dt = d/dx / h.
    const T inv_h = T(1) / opt_.sample_period_s;
    T scale = T(1);
    std::array<Vec<T, N>*, 5> dst{&out.q_rad, &out.dq_rad_s, &out.ddq_rad_s2, &out.d3q_rad_s3,
                                  &out.d4q_rad_s4};
    for (int m = 0; m <= 4; ++m) {
      Vec<T, N> acc = Vec<T, N>::Zero();
      for (int r = 0; r < 6; ++r) acc += basis_derivative(r, m, u) * c[static_cast<std::size_t>(r)];
      *dst[static_cast<std::size_t>(m)] = acc * scale;
      scale *= inv_h;
    }
    return out;
  }

 private:
  static constexpr double kA0 = 73.0 / 40.0;
  static constexpr double kA1 = -7.0 / 15.0;
  static constexpr double kA2 = 13.0 / 240.0;
  // Uniform quintic B-spline on a segment: weight of c_{j-2+r} at x = j + u is
  // sum_k kBasis[r][k] u^k (computed from the truncated-power form, exact rationals).
  static constexpr double kBasis[6][6] = {
      {1.0 / 120, -1.0 / 24, 1.0 / 12, -1.0 / 12, 1.0 / 24, -1.0 / 120},
      {13.0 / 60, -5.0 / 12, 1.0 / 6, 1.0 / 6, -1.0 / 6, 1.0 / 24},
      {11.0 / 20, 0.0, -1.0 / 2, 0.0, 1.0 / 4, -1.0 / 12},
      {13.0 / 60, 5.0 / 12, 1.0 / 6, -1.0 / 6, -1.0 / 6, 1.0 / 12},
      {1.0 / 120, 1.0 / 24, 1.0 / 12, 1.0 / 12, 1.0 / 24, -1.0 / 24},
      {0.0, 0.0, 0.0, 0.0, 0.0, 1.0 / 120},
  };

  // d^m/du^m of weight r at u, m = 0..4: the coefficients k!/(k-m)! kBasis[r][k], in T at
  // compile time (no double arithmetic on a float target), then Horner.
  struct DerivativeTable {
    T c[5][6][6];
  };
  static constexpr DerivativeTable make_table() {
    DerivativeTable t{};
    for (int m = 0; m < 5; ++m)
      for (int r = 0; r < 6; ++r)
        for (int k = m; k < 6; ++k) {
          double f = 1.0;  // k! / (k - m)!
          for (int i = 0; i < m; ++i) f *= static_cast<double>(k - i);
          t.c[m][r][k] = static_cast<T>(kBasis[r][k] * f);
        }
    return t;
  }
  static constexpr DerivativeTable kTable = make_table();

  static T basis_derivative(int r, int m, T u) {
    T acc = T(0);
    for (int k = 5; k >= m; --k) acc = acc * u + kTable.c[m][r][k];
    return acc;
  }

  Vec<T, N>& at(std::uint32_t index) { return ring_[index % static_cast<std::uint32_t>(Capacity)]; }

  // Waypoint k for the curve: before the first, the line through the first two (or the first,
  // at rest, while it is the only one).
  Vec<T, N> waypoint(long long k) {
    if (k >= static_cast<long long>(first_)) return at(static_cast<std::uint32_t>(k));
    if (newest_received_ == first_) return at(first_);
    const T back = static_cast<T>(k - static_cast<long long>(first_));  // < 0
    return at(first_) + back * (at(first_ + 1) - at(first_));
  }

  void hold_until(std::uint32_t index) {
    // Bounded: at most Capacity periods are written (a sample() far ahead of the stream holds
    // the newest waypoint over the whole span; only the last Capacity of it can matter).
    const Vec<T, N> last = at(newest_);
    if (index - newest_ > static_cast<std::uint32_t>(Capacity)) {
      const std::uint32_t skip = index - newest_ - static_cast<std::uint32_t>(Capacity);
      newest_ += skip;
      counters_.held += skip;
      held_in_row_ = skip > 0xFFFFFFFFu - held_in_row_ ? 0xFFFFFFFFu : held_in_row_ + skip;
    }
    while (newest_ < index) {
      at(++newest_) = last;
      ++counters_.held;
      if (held_in_row_ < 0xFFFFFFFFu) ++held_in_row_;
    }
  }

  WaypointResult reject(WaypointResult why, std::uint32_t& counter) {
    ++counter;
    return why;
  }

  StreamOptions<T> opt_;
  std::uint64_t sample_period_ns_;  // 0: not a whole number of nanoseconds below 4.29 s
  ConfigStatus config_{};
  std::array<Vec<T, N>, Capacity> ring_{};
  bool have_ = false;
  std::uint32_t first_ = 0;
  std::uint32_t newest_ = 0;           // newest index in the ring (received, filled or held)
  std::uint32_t newest_received_ = 0;  // newest index received
  std::uint32_t oldest_needed_ = 0;    // j - 4 of the latest sample(): the ring must keep it
  std::uint32_t held_in_row_ = 0;  // held periods since the last accepted waypoint
  StreamCounters counters_{};
};

}  // namespace fj
