#pragma once
// Collision detection and reaction on the tick path: the momentum observer
// (fj/observer/momentum_observer.hpp) on every sample the law gets, its contact and collision
// events logged (tick, joint, level), and on the first collision a latched reaction that
// replaces the law's torque until an explicit resume (clear_reaction):
//   kNone     detect and log only; the law keeps running.
//   kStop     brake-like hold: the motors held where they were at the detection,
//             tau = g(q_bar(theta_hold)) + K_s (theta_hold - theta) - D theta'.
//   kGravity  gravity-compensated torque mode (the arm floats, zero g):
//             tau = g(q_bar(theta)) - D theta'.
//   kReflex   the same, plus a torque along the residual (the arm yields to the contact):
//             tau = g(q_bar(theta)) + K_R r - D theta'.
// theta, theta' are the motor's, joint side; g(q_bar(theta)) is the 2007 paper's motor-side
// gravity (static_link_position.hpp), so no link acceleration or velocity enters the reaction.
// Allocation-free, no exceptions, bounded time (one observer update and at most
// kStaticIterations + 1 gravity evaluations per tick); float or double (the Model's scalar).
#include <cstdint>

#include "fj/control/measurement.hpp"
#include "fj/hal/tick.hpp"
#include "fj/interaction/static_link_position.hpp"
#include "fj/math/checks.hpp"
#include "fj/observer/momentum_observer.hpp"

namespace fj {

// Stable numbers (summaries).
enum class CollisionReaction : std::uint8_t { kNone = 0, kStop = 1, kGravity = 2, kReflex = 3 };

constexpr const char* describe(CollisionReaction r) {
  switch (r) {
    case CollisionReaction::kNone: return "none";
    case CollisionReaction::kStop: return "stop";
    case CollisionReaction::kGravity: return "gravity";
    case CollisionReaction::kReflex: return "reflex";
  }
  return "unknown";
}

constexpr const char* describe(ContactLevel l) {
  switch (l) {
    case ContactLevel::kNone: return "none";
    case ContactLevel::kContact: return "contact";
    case ContactLevel::kCollision: return "collision";
  }
  return "unknown";
}

template <class T, int N>
struct InteractionOptions {
  MomentumObserverOptions<T, N> observer{};
  CollisionReaction reaction = CollisionReaction::kNone;
  // D of every reaction, motor side, joint side units [N m s/rad]; >= 0.
  Vec<T, N> damping_Nms_per_rad = Vec<T, N>::Zero();
  // K_s of kStop [N m/rad]; >= 0.
  Vec<T, N> stop_stiffness_Nm_per_rad = Vec<T, N>::Zero();
  // K_R of kReflex [1]: the torque along r per N m of r; >= 0.
  T reflex_gain = T(1);

  bool valid() const {
    return observer.valid() && all_finite(damping_Nms_per_rad) && (damping_Nms_per_rad.array() >= T(0)).all() &&
           all_finite(stop_stiffness_Nm_per_rad) && (stop_stiffness_Nm_per_rad.array() >= T(0)).all() &&
           reflex_gain >= T(0) && reflex_gain < T(1e6);
  }
};

// A joint's level rising (none -> contact, contact -> collision), or a collision dropping back.
struct InteractionEvent {
  Tick tick = 0;
  std::int8_t joint = -1;
  ContactLevel level = ContactLevel::kNone;  // the level entered
};

template <FlexibleJointModel Model, int kMaxEvents = 16>
class InteractionMonitor {
 public:
  using T = typename Model::Scalar;
  static constexpr int N = Model::kDof;
  static constexpr bool kEnabled = true;
  using Vector = Vec<T, N>;
  using Options = InteractionOptions<T, N>;

  InteractionMonitor(const Model& model, const Options& options)
      : model_(model), opt_(options), observer_(model, options.observer), valid_(options.valid()) {}

  bool valid() const { return valid_; }
  const Options& options() const { return opt_; }

  /// Context: loop. The next sample starts the observer (r = 0 there: the arm is free) and
  /// ends a reaction in force; the event log and the counters are kept.
  void restart() {
    started_ = false;
    reacting_ = false;
  }

  /// Context: loop. An explicit resume: the reaction ends, the law's torque passes again, and
  /// the observer restarts at the next sample.
  void clear_reaction() { restart(); }

  /// Context: loop, once per period with the law's torque. Returns the torque to send: the
  /// law's, or the reaction's while one is latched. A sample that is not finite, or an invalid
  /// monitor, passes the law's torque unchanged (the loop faults on such a sample itself).
  Vector react(const JointMeasurement<T, N>& y, const Vector& tau_law_Nm, Tick now) {
    if (!valid_ || !y.finite()) return tau_law_Nm;
    if (!started_) {
      observer_.reset(y);
      started_ = true;
      for (int i = 0; i < N; ++i) levels_[i] = ContactLevel::kNone;
    } else {
      (void)observer_.update(y);
    }
    log_levels(now);
    if (!reacting_ && observer_.detected() && opt_.reaction != CollisionReaction::kNone) {
      reacting_ = true;
      reaction_tick_ = now;
      ++reactions_;
      theta_hold_rad_ = y.qm_rad;
      hold_gravity_Nm_ = motor_side_gravity_Nm(model_, theta_hold_rad_);
    }
    if (!reacting_) return tau_law_Nm;
    const Vector damping = -opt_.damping_Nms_per_rad.cwiseProduct(y.dqm_rad_s);
    switch (opt_.reaction) {
      case CollisionReaction::kStop:
        return hold_gravity_Nm_ + opt_.stop_stiffness_Nm_per_rad.cwiseProduct(theta_hold_rad_ - y.qm_rad) +
               damping;
      case CollisionReaction::kGravity: return motor_side_gravity_Nm(model_, y.qm_rad) + damping;
      case CollisionReaction::kReflex:
        return motor_side_gravity_Nm(model_, y.qm_rad) + opt_.reflex_gain * observer_.residual() + damping;
      case CollisionReaction::kNone: break;
    }
    return tau_law_Nm;
  }

  const MomentumObserver<Model>& observer() const { return observer_; }
  const Vector& residual() const { return observer_.residual(); }
  // The highest level of any joint at the last sample.
  ContactLevel level() const {
    return observer_.detected() ? ContactLevel::kCollision
           : observer_.contact() ? ContactLevel::kContact
                                 : ContactLevel::kNone;
  }
  bool reacting() const { return reacting_; }
  // The tick the reaction in force (or the last one) began; reactions(): how many began.
  Tick reaction_tick() const { return reaction_tick_; }
  std::uint32_t reactions() const { return reactions_; }
  // Rising edges counted since construction, per level.
  std::uint32_t contact_events() const { return contact_events_; }
  std::uint32_t collision_events() const { return collision_events_; }
  // The first kMaxEvents level changes (events_dropped() counts the rest).
  int event_count() const { return event_count_; }
  const InteractionEvent& event(int i) const { return events_[i]; }
  std::uint32_t events_dropped() const { return events_dropped_; }

 private:
  void log_levels(Tick now) {
    for (int i = 0; i < N; ++i) {
      const ContactLevel l = observer_.level(i);
      if (l == levels_[i]) continue;
      if (l > levels_[i]) {
        if (l == ContactLevel::kCollision) ++collision_events_;
        else ++contact_events_;
        if (levels_[i] == ContactLevel::kNone && l == ContactLevel::kCollision) ++contact_events_;
      }
      levels_[i] = l;
      if (event_count_ < kMaxEvents) {
        events_[event_count_++] = {now, static_cast<std::int8_t>(i), l};
      } else if (events_dropped_ != 0xFFFFFFFFu) {
        ++events_dropped_;
      }
    }
  }

  Model model_;
  Options opt_;
  MomentumObserver<Model> observer_;
  bool valid_ = false;
  bool started_ = false;
  bool reacting_ = false;
  Tick reaction_tick_ = 0;
  std::uint32_t reactions_ = 0;
  Vector theta_hold_rad_ = Vector::Zero();
  Vector hold_gravity_Nm_ = Vector::Zero();
  ContactLevel levels_[N] = {};
  std::uint32_t contact_events_ = 0;
  std::uint32_t collision_events_ = 0;
  InteractionEvent events_[kMaxEvents] = {};
  int event_count_ = 0;
  std::uint32_t events_dropped_ = 0;
};

// The loop without collision handling (FirmwareLoop's default): no code on the tick path.
struct NoInteraction {
  static constexpr bool kEnabled = false;
};

}  // namespace fj
