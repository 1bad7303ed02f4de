#pragma once
// The desired link trajectory a controller tracks: one of the bounded C^4 families, selected at
// configuration time, or a reference streamed at run time (StreamedReference, owned by the
// composition root, which also feeds it the waypoints). A tagged value (no virtual call, no heap)
// so that it lives inside the controller object on a microcontroller.
#include <cstdint>

#include "fj/trajectory/fourier_series.hpp"
#include "fj/trajectory/rest_to_rest.hpp"
#include "fj/trajectory/sinusoid.hpp"
#include "fj/trajectory/streamed_reference.hpp"

namespace fj {

enum class TrajectoryKind : std::uint8_t { kSinusoid = 0, kRestToRest = 1, kStreamed = 2, kFourier = 3 };

template <class T, int N>
struct DesiredTrajectory {
  TrajectoryKind kind = TrajectoryKind::kSinusoid;
  Sinusoid<T, N> sinusoid{};
  RestToRest<T, N> rest_to_rest{};
  FourierSeries<T, N> fourier{};
  StreamedReference<T, N>* stream = nullptr;  // kStreamed: not owned
  // A start blend (FirmwareLoop, LoopOptions::start_blend_s; compiled-in kinds only): the
  // reference plus a C4 rest-to-rest move of the offset (arm - reference at the start) to zero,
  // so it starts where the arm is and is the trajectory itself once the blend is over. The loop
  // restarts a compiled-in kind's clock at every run start, so t0 is 0 there and its seconds
  // exact.
  bool blending = false;
  RestToRest<T, N> blend{};

  void blend_from(const Vec<T, N>& q_rad, const RunTime<T>& t0, T duration_s) {
    blending = false;
    blend.start_rad = q_rad - sample(t0).q_rad;
    blend.goal_rad.setZero();
    blend.start_s = t0.seconds();
    blend.duration_s = duration_s;
    blending = kind != TrajectoryKind::kStreamed && duration_s > T(0);
  }

  ConfigStatus validate() const {
    switch (kind) {
      case TrajectoryKind::kSinusoid: return sinusoid.validate();
      case TrajectoryKind::kRestToRest: return rest_to_rest.validate();
      case TrajectoryKind::kFourier: return fourier.validate();
      case TrajectoryKind::kStreamed:
        return stream ? stream->config_status()
                      : ConfigStatus{ConfigError::kOutOfRange, "trajectory.stream (none attached)"};
    }
    return {ConfigError::kOutOfRange, "trajectory.kind"};
  }

  // A streamed reference that has run out of waypoints (or has none attached); never for the
  // compiled-in kinds.
  bool streamed() const { return kind == TrajectoryKind::kStreamed; }
  bool starved() const { return kind == TrajectoryKind::kStreamed && (stream == nullptr || stream->starved()); }

  TrajectorySample<T, N> sample(const RunTime<T>& t) const {
    TrajectorySample<T, N> s = base_sample(t);
    if (blending) {
      const TrajectorySample<T, N> b = blend.sample(t);
      s.q_rad += b.q_rad;
      s.dq_rad_s += b.dq_rad_s;
      s.ddq_rad_s2 += b.ddq_rad_s2;
      s.d3q_rad_s3 += b.d3q_rad_s3;
      s.d4q_rad_s4 += b.d4q_rad_s4;
    }
    return s;
  }

 private:
  TrajectorySample<T, N> base_sample(const RunTime<T>& t) const {
    switch (kind) {
      case TrajectoryKind::kSinusoid: return sinusoid.sample(t);
      case TrajectoryKind::kRestToRest: return rest_to_rest.sample(t);
      case TrajectoryKind::kFourier: return fourier.sample(t);
      case TrajectoryKind::kStreamed: return stream ? stream->sample(t) : TrajectorySample<T, N>{};
    }
    return {};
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
