#pragma once
// The desired link trajectory a controller tracks: one of the bounded C^4 families, selected at
// configuration time, or a reference streamed at run time (StreamedReference, owned by the
// composition root, which also feeds it the waypoints). A tagged value (no virtual call, no heap)
// so that it lives inside the controller object on a microcontroller.
#include <array>
#include <cmath>
#include <cstddef>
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
  // Given the arm's velocity too, the blend also carries the velocity offset (arm - reference
  // at the start) to zero (dv T h(u), h below; C4 at both ends), so the reference starts in the
  // arm's state: a law restarted on a moving arm (after a fall at zero torque) starts at
  // s_l = 0. Measured without it: a restart at 4.7 rad/s put the paper's law into a chatter at
  // the torque limit that did not end (k above 100; tests/closed_loop/resume_after_loss_test.cpp).
  bool blending = false;
  RestToRest<T, N> blend{};
  Vec<T, N> blend_dq_rad_s = Vec<T, N>::Zero();  // velocity offset at the blend's start
  T blend_velocity_duration_s = T(1);             // its move to zero takes this long
  // max p'(u) of RestToRest's profile (at u = 1/2: 630/256).
  static constexpr double kRestToRestPeakRate = 2.4609375;

  void blend_from(const Vec<T, N>& q_rad, const RunTime<T>& t0, T duration_s) {
    set_blend(q_rad, t0, duration_s, nullptr, nullptr);
  }
  // The same from the arm's state (q, dq); the offset's move to zero then also takes long enough
  // that its peak rate (2.46 |offset| / duration for this C4 profile) stays within
  // max_offset_rate_rad_s per joint (an arm that fell a whole turn is not pulled back in 1 s).
  void blend_from(const Vec<T, N>& q_rad, const Vec<T, N>& dq_rad_s, const RunTime<T>& t0, T duration_s,
                  const Vec<T, N>& max_offset_rate_rad_s) {
    set_blend(q_rad, t0, duration_s, &dq_rad_s, &max_offset_rate_rad_s);
  }

  // The k-th derivative (k = 0..4) in u of h(u) = u (1-u)^5 (1 + 5u + 15u^2 + 35u^3)
  // = u - 70u^5 + 224u^6 - 280u^7 + 160u^8 - 35u^9: h'(0) = 1, h(0) and its other derivatives up
  // to the 4th are 0 at u = 0, all up to the 4th are 0 at u = 1; max h = 0.247 (at u = 0.26).
  static T velocity_profile(T u, int k) {
    std::array<T, 10> c{T(0), T(1), T(0), T(0), T(0), T(-70), T(224), T(-280), T(160), T(-35)};
    for (int d = 0; d < k; ++d) {
      for (std::size_t i = 0; i + 1 < c.size(); ++i) c[i] = c[i + 1] * T(static_cast<int>(i + 1));
      c[c.size() - 1] = T(0);
    }
    T acc = T(0);
    for (std::size_t i = c.size(); i-- > 0;) acc = acc * u + c[i];
    return acc;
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
      const T u = t.seconds_after(blend.start_s) / blend_velocity_duration_s;
      if (u >= T(0) && u < T(1)) {
        // d^k/dt^k of dv T h(u) = dv h^(k)(u) / T^(k-1).
        const T dur = blend_velocity_duration_s, inv = T(1) / blend_velocity_duration_s;
        s.q_rad += blend_dq_rad_s * (dur * velocity_profile(u, 0));
        s.dq_rad_s += blend_dq_rad_s * velocity_profile(u, 1);
        s.ddq_rad_s2 += blend_dq_rad_s * (velocity_profile(u, 2) * inv);
        s.d3q_rad_s3 += blend_dq_rad_s * (velocity_profile(u, 3) * inv * inv);
        s.d4q_rad_s4 += blend_dq_rad_s * (velocity_profile(u, 4) * inv * inv * inv);
      }
    }
    return s;
  }

 private:
  void set_blend(const Vec<T, N>& q_rad, const RunTime<T>& t0, T duration_s, const Vec<T, N>* dq_rad_s,
                 const Vec<T, N>* max_offset_rate_rad_s) {
    blending = false;
    const TrajectorySample<T, N> r = sample(t0);
    blend.start_rad = q_rad - r.q_rad;
    blend.goal_rad.setZero();
    blend.start_s = t0.seconds();
    blend.duration_s = duration_s;
    blend_velocity_duration_s = duration_s;
    if (max_offset_rate_rad_s != nullptr)
      for (int i = 0; i < N; ++i) {
        const T rate = (*max_offset_rate_rad_s)(i);
        const T needed = T(kRestToRestPeakRate) * std::fabs(blend.start_rad(i)) / rate;
        if (rate > T(0) && needed > blend.duration_s) blend.duration_s = needed;
      }
    blend_dq_rad_s = dq_rad_s != nullptr ? Vec<T, N>(*dq_rad_s - r.dq_rad_s) : Vec<T, N>::Zero();
    blending = kind != TrajectoryKind::kStreamed && duration_s > T(0);
  }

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
