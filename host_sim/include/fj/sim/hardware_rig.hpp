#pragma once
// The simulated hardware of one arm: the plant (RK4, double), one SimDrive and one
// SimLinkEncoder per joint, all on a SimCanBus the caller owns, stepping in lockstep.
//
// Data flow (what the firmware path sees): the drive of joint j applies its held torque (motor
// side, clipped) times its gear ratio as the joint-side torque tau_j of the plant (which applies
// its own PlantOptions saturation on top); it reports the plant's q_m, dq_m as
// Get_Encoder_Estimates; the link encoder of joint j reports q_l, dq_l as counts.
//
// advance(dt_us) splits [t, t + dt] into plant_substeps pieces with integer-microsecond
// boundaries b_k = t + dt * k / plant_substeps (uneven by at most 1 us when dt is not a
// multiple). For each piece [b_k, b_k+1]:
//   (a) bus.advance_to(b_k)       frames due by b_k arrive (the firmware's commands sent at t);
//   (b) drives.process_rx(b_k)    commands take effect at b_k, the watchdog is checked;
//   (c) the plant integrates one RK4 step of (b_k+1 - b_k) us with the drives' torques held;
//   (d) bus.advance_to(b_k+1); drives and encoders publish what is due at b_k+1 from the
//       state at b_k+1 (their frames are ready at b_k+1); bus.advance_to(b_k+1) again moves
//       them on.
// The constructor does (d) at the start time, so the first firmware tick has data. With an
// ideal wire (bitrate_bps 0, latency 0) a frame published at b arrives at b: the firmware's
// tick at t reads the state at t, and its command sent at t acts from t, exactly as the direct
// path. With a serialised wire, each frame arrives at the first substep boundary after its
// end of frame + latency: that delay (at least one frame time; at most the worst-case response
// time of protocol.md, one period, plus one substep) is the transport latency the firmware
// must tolerate.
//
// Instantiated for OneLinkArm<double> and TwoLinkPlanarArm<double>. Host-only.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <vector>

#include "fj/config_status.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/model/one_link_arm.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/protocol/bus_layout.hpp"
#include "fj/sim/plant.hpp"
#include "fj/sim/sim_can_bus.hpp"
#include "fj/sim/sim_drive.hpp"
#include "fj/sim/sim_link_encoder.hpp"

namespace fj::sim {

template <std::size_t N>
struct HardwareRigOptions {
  // Node ids of the drives and the link encoders' wire configuration (counts per rev, zero,
  // direction, range): the same layout the firmware decodes with.
  protocol::BusLayout<N> layout{};
  std::array<SimDriveOptions, N> drives{};  // gear ratio, torque limit, watchdog, rates
  std::array<SimLinkEncoderOptions, N> link_encoders{};  // rate, noise, seed
  // RK4 steps per advance(); 10 at a 1 ms period = 0.1 ms, the direct path's default
  // (scenario `plant_substeps`), which resolves the fastest plant mode.
  std::uint32_t plant_substeps = 10;

  ConfigStatus validate() const {
    const ConfigStatus l = layout.validate();
    if (!l.ok()) return l;
    for (std::size_t j = 0; j < N; ++j) {
      const ConfigStatus d = drives[j].validate();
      if (!d.ok()) return d;
      const ConfigStatus e = link_encoders[j].validate();
      if (!e.ok()) return e;
    }
    if (plant_substeps == 0) return {ConfigError::kNotPositive, "rig.plant_substeps"};
    return {};
  }
};

// The reference two-joint bus with 17-bit single-turn link encoders (single_turn_link_encoder:
// zero at mid-range) and otherwise default drives and encoders (distinct noise seeds).
HardwareRigOptions<2> reference_two_joint_rig_options();

template <FlexibleJointModel Model>
class HardwareRig {
 public:
  static_assert(std::is_same_v<typename Model::Scalar, double>, "the plant is simulated in double");
  static constexpr int kDof = Model::kDof;
  static constexpr std::size_t kJoints = static_cast<std::size_t>(Model::kDof);
  using State = PlantState<double, kDof>;
  using Vector = Vec<double, kDof>;

  // Attaches 2 N endpoints to `bus` ("drive<j>" with an acceptance filter on its node id,
  // "link<j>" transmit-only; the bus must outlive the rig) and
  // starts at bus.now_us() with the plant at `initial`. Throws std::invalid_argument if
  // options.validate() fails.
  HardwareRig(SimCanBus& bus, const Plant<Model>& plant, const State& initial,
              const HardwareRigOptions<kJoints>& options);
  HardwareRig(const HardwareRig&) = delete;
  HardwareRig& operator=(const HardwareRig&) = delete;

  // Moves the whole rig (and the bus) from now_us() to now_us() + dt_us; see the file comment.
  void advance(std::uint64_t dt_us);

  // Engaged: the plant is frozen at its current state (step (c) is skipped) while the bus,
  // drives and encoders keep running, so a firmware can boot and arm the drives against an arm
  // sitting on its brakes and release it at the exact initial state. A modelling device, not a
  // brake model: the held state keeps its velocities, and the drives' torques act on nothing.
  void set_brake(bool engaged) { braked_ = engaged; }
  bool braked() const { return braked_; }

  const State& state() const { return state_; }
  std::uint64_t now_us() const { return now_us_; }
  const Plant<Model>& plant() const { return plant_; }
  SimDrive& drive(std::size_t j) { return *drives_.at(j); }
  const SimDrive& drive(std::size_t j) const { return *drives_.at(j); }
  SimLinkEncoder& encoder(std::size_t j) { return *encoders_.at(j); }
  const SimLinkEncoder& encoder(std::size_t j) const { return *encoders_.at(j); }
  // Joint-side torques the drives apply now (before the plant's own saturation).
  Vector applied_torque_Nm() const;
  const HardwareRigOptions<kJoints>& options() const { return options_; }

 private:
  void publish_all(std::uint64_t at_us);

  SimCanBus* bus_;
  Plant<Model> plant_;
  State state_;
  HardwareRigOptions<kJoints> options_;
  std::vector<std::unique_ptr<SimDrive>> drives_;
  std::vector<std::unique_ptr<SimLinkEncoder>> encoders_;
  std::uint64_t now_us_;
  bool braked_ = false;
};

extern template class HardwareRig<OneLinkArm<double>>;
extern template class HardwareRig<TwoLinkPlanarArm<double>>;

}  // namespace fj::sim
