#pragma once
// What the loop knows about each joint's motor and link angles, built from accepted frames only
// (the drives' own status is the DriveBus's: hal/drive.hpp). Every
// value is a Sample carrying the tick it arrived in, so its age is data (fault 200 when stale).
// A single-turn link encoder is unwrapped: a reading more than half a turn from the previous one
// crossed the 0 / cpr - 1 wrap, so the link angle stays continuous past +-pi (multi-turn). The
// first reading ever is taken as it is (zero_offset_counts sets where that puts it); clear()
// keeps the turn count, so an arm that swung past +-pi while the loop was stopped (readings keep
// arriving in every state) is measured as it is after recovery. An unwrap gone wrong (the link
// moved over half a turn between two readings) shows as a 2 pi deflection, which
// max_deflection_rad stops.
#include <array>
#include <cstdint>

#include "fj/hal/drive.hpp"
#include "fj/hal/sample.hpp"
#include "fj/loop/loop_options.hpp"
#include "fj/loop/velocity_estimator.hpp"
#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/protocol/sequence_tracker.hpp"

namespace fj {

template <class T>
struct JointSample {
  T position_rad = T(0);
  T velocity_rad_s = T(0);
};

template <class T, std::size_t N>
class JointFeedback {
 public:
  explicit JointFeedback(const LoopOptions<T, N>& options) : opt_(options) {
    for (std::size_t j = 0; j < N; ++j) {
      motor_estimator_[j].configure(options.estimator_bandwidth_rad_s, options.period_s);
      link_estimator_[j].configure(options.estimator_bandwidth_rad_s, options.period_s);
    }
  }

  // Forget every sample (after a restart of the run or a bus-off recovery).
  void clear() {
    for (std::size_t j = 0; j < N; ++j) {
      motor_[j] = {};
      link_[j] = {};
      motor_estimator_[j].clear();
      link_estimator_[j].clear();
      link_sequence_[j].resynchronise();
    }
  }

  // Once per tick before ingesting that tick's frames.
  void predict() {
    for (std::size_t j = 0; j < N; ++j) {
      motor_estimator_[j].predict();
      link_estimator_[j].predict();
    }
  }

  // A drive's accepted feedback (motor shaft, rev and rev/s), reflected through its gear.
  void ingest_motor(std::size_t j, const hal::DriveFeedback& f, Tick now) {
    const auto& conv = opt_.drives[j];
    const T pos = conv.joint_position_rad(f.position_rev);
    motor_estimator_[j].correct(pos);
    const T vel = opt_.motor_velocity == VelocitySource::kReported
                      ? conv.joint_velocity_rad_s(f.velocity_rev_s)
                      : motor_estimator_[j].velocity();
    motor_[j] = Sample<JointSample<T>>::at({pos, vel}, now);
  }

  // A link encoder's accepted state. Returns the number of its frames found lost (sequence gaps).
  std::uint32_t ingest_link(std::size_t j, const protocol::link::LinkEncoderState& state, Tick now) {
    const auto& cfg = opt_.bus.link_encoders[j];
    const std::uint32_t lost = link_sequence_[j].update(state.sequence);
    const T pos = cfg.template position_rad<T>(unwrap(j, cfg, state.position_counts));
    link_estimator_[j].correct(pos);
    const T vel = opt_.link_velocity == VelocitySource::kReported
                      ? cfg.template velocity_rad_s<T>(state.velocity_raw)
                      : link_estimator_[j].velocity();
    link_[j] = Sample<JointSample<T>>::at({pos, vel}, now);
    return lost;
  }

  const Sample<JointSample<T>>& motor(std::size_t j) const { return motor_[j]; }
  const Sample<JointSample<T>>& link(std::size_t j) const { return link_[j]; }
  std::uint32_t link_wraps() const {
    std::uint32_t n = 0;
    for (const auto& u : link_unwrap_) n += u.wraps;
    return n;
  }
  std::uint32_t link_frames_lost() const {
    std::uint32_t n = 0;
    for (const auto& s : link_sequence_) n += s.frames_lost();
    return n;
  }

  // The oldest feedback age over all joints and both sensors (kNeverTick if any is missing).
  Tick oldest_feedback_age(Tick now) const {
    Tick worst = 0;
    for (std::size_t j = 0; j < N; ++j) {
      const Tick a = motor_[j].age(now);
      const Tick b = link_[j].age(now);
      worst = a > worst ? a : worst;
      worst = b > worst ? b : worst;
    }
    return worst;
  }

 private:
  struct Unwrap {
    bool have = false;
    std::int32_t last_counts = 0;
    std::int64_t unwrapped = 0;
    std::uint32_t wraps = 0;  // crossings of the wrap seen (either direction)
  };

  std::int64_t unwrap(std::size_t joint, const protocol::link::LinkEncoderConfig& cfg,
                      std::int32_t counts) {
    Unwrap& u = link_unwrap_[joint];
    if (!cfg.single_turn() || !u.have) {
      u = {true, counts, counts, u.wraps};
      return counts;
    }
    const auto cpr = static_cast<std::int64_t>(cfg.counts_per_rev);
    std::int64_t delta = static_cast<std::int64_t>(counts) - u.last_counts;
    if (2 * delta > cpr) {
      delta -= cpr;
      ++u.wraps;
    } else if (2 * delta < -cpr) {
      delta += cpr;
      ++u.wraps;
    }
    u.last_counts = counts;
    u.unwrapped += delta;
    return u.unwrapped;
  }

  LoopOptions<T, N> opt_;
  std::array<Sample<JointSample<T>>, N> motor_{};
  std::array<Sample<JointSample<T>>, N> link_{};
  std::array<VelocityEstimator<T>, N> motor_estimator_{};
  std::array<VelocityEstimator<T>, N> link_estimator_{};
  std::array<protocol::SequenceTracker, N> link_sequence_{};
  std::array<Unwrap, N> link_unwrap_{};
};

}  // namespace fj
