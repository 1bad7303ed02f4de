#pragma once
// The desired link trajectory a controller tracks: one of the bounded C^4 families, selected at
// configuration time. A tagged value (no virtual call, no heap) so that it lives inside the
// controller object on a microcontroller.
#include <cstdint>

#include "fj/trajectory/rest_to_rest.hpp"
#include "fj/trajectory/sinusoid.hpp"

namespace fj {

enum class TrajectoryKind : std::uint8_t { kSinusoid = 0, kRestToRest = 1 };

template <class T, int N>
struct DesiredTrajectory {
  TrajectoryKind kind = TrajectoryKind::kSinusoid;
  Sinusoid<T, N> sinusoid{};
  RestToRest<T, N> rest_to_rest{};

  ConfigStatus validate() const {
    return kind == TrajectoryKind::kSinusoid ? sinusoid.validate() : rest_to_rest.validate();
  }

  TrajectorySample<T, N> sample(T t_s) const {
    return kind == TrajectoryKind::kSinusoid ? sinusoid.sample(t_s) : rest_to_rest.sample(t_s);
  }
};

// The paper's Section 5 trajectory: q1d = 1 - 0.5 sin t, q2d = 1.2 - 0.4 sin t [rad].
template <class T>
DesiredTrajectory<T, 2> paper_trajectory() {
  DesiredTrajectory<T, 2> d;
  d.kind = TrajectoryKind::kSinusoid;
  d.sinusoid.offset_rad << T(1.0), T(1.2);
  d.sinusoid.amplitude_rad << T(-0.5), T(-0.4);
  d.sinusoid.frequency_rad_s << T(1), T(1);
  d.sinusoid.phase_rad << T(0), T(0);
  return d;
}

}  // namespace fj
