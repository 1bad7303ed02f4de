#pragma once
// The simulated hardware of one arm: the plant (RK4, double), one drive (SimDrive, an ODrive on
// CANSimple, or SimCia402Drive, a CiA 402 servo drive, as options.drive_protocol says) and one
// SimLinkEncoder per joint, on a bus the caller owns (SimCanBus on the host; the heap-free
// StaticCanBus where the rig runs on the target, in the PIL image), or on one bus per joint group
// (hardware.bus_of_joint), stepping in lockstep.
//
// Data flow (what the firmware path sees): the drive of joint j applies its held torque (motor
// side, clipped) times its gear ratio as the joint-side torque tau_j of the plant (which applies
// its own PlantOptions saturation on top); it reports the plant's q_m, dq_m (Get_Encoder_Estimates
// on its own schedule; CiA 402: TPDO2 at each SYNC, of the state the last publish left); the
// link encoder of joint j reports q_l, dq_l as counts.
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
// Heap-free and exception-free itself (fixed storage for the nodes); explicitly instantiated
// for OneLinkArm<double> and TwoLinkPlanarArm<double> on SimCanBus (hardware_rig.cpp).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <type_traits>

#include "fj/config_status.hpp"
#include "fj/model/flexible_joint_model.hpp"
#include "fj/model/one_link_arm.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/protocol/bus_layout.hpp"
#include "fj/sim/plant.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"
#include "fj/sim/drive_protocol.hpp"
#include "fj/sim/sim_can_bus.hpp"
#include "fj/sim/sim_cia402_drive.hpp"
#include "fj/sim/sim_drive.hpp"
#include "fj/sim/sim_link_encoder.hpp"

namespace fj::sim {

template <std::size_t N>
struct HardwareRigOptions {
  DriveProtocol drive_protocol = DriveProtocol::kCanSimple;
  // Node ids of the drives and the link encoders' wire configuration (counts per rev, zero,
  // direction, range): the same layout the firmware decodes with.
  protocol::BusLayout<N> layout{};
  // Gear ratio, torque limit, watchdog (CiA 402: the RPDO timeout), heartbeat and boot times.
  std::array<SimDriveOptions, N> drives{};
  // CiA 402 only: rated torque and encoder increments of each drive.
  std::array<protocol::cia402::DriveScaling, N> cia402{};
  // CiA 402 only: boot by SDO (scenario hardware.cia402_boot: sdo). The simulated drives boot
  // with their dictionary's factory defaults and the master writes these tables
  // (fj/protocol/canopen_boot_sequence.hpp); false: the drives hold the fixed mapping already.
  bool cia402_sdo_boot = false;
  std::array<protocol::cia402::BusBootTable, N> cia402_boot_tables{};
  protocol::canopen::BootTimeouts cia402_boot_timeouts{};
  // CiA 402 only: faults of each simulated drive (scenario faults.cia402_*).
  std::array<SimCia402DriveFaults, N> cia402_faults{};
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
      if (drive_protocol == DriveProtocol::kCia402) {
        const ConfigStatus c = cia402[j].validate();
        if (!c.ok()) return c;
      }
    }
    if (plant_substeps == 0) return {ConfigError::kNotPositive, "rig.plant_substeps"};
    return {};
  }
};

// The reference two-joint bus with 17-bit single-turn link encoders (single_turn_link_encoder:
// zero at mid-range) and otherwise default drives and encoders (distinct noise seeds).
HardwareRigOptions<2> reference_two_joint_rig_options();

// Endpoint names of the rig's nodes (static strings: StaticCanBus keeps the pointer).
inline constexpr const char* kRigDriveEndpointNames[] = {"drive0", "drive1", "drive2", "drive3",
                                                         "drive4", "drive5", "drive6", "drive7"};
inline constexpr const char* kRigLinkEndpointNames[] = {"link0", "link1", "link2", "link3",
                                                        "link4", "link5", "link6", "link7"};

// Bus: SimCanBus or StaticCanBus (attach, set_acceptance_filter, set_receive_enabled,
// advance_to, now_us, and a nested Endpoint implementing hal::CanBus).
template <FlexibleJointModel Model, class Bus = SimCanBus>
class HardwareRig {
 public:
  static_assert(std::is_same_v<typename Model::Scalar, double>, "the plant is simulated in double");
  static constexpr int kDof = Model::kDof;
  static constexpr std::size_t kJoints = static_cast<std::size_t>(Model::kDof);
  static_assert(kJoints <= std::size(kRigDriveEndpointNames), "name more rig endpoints");
  using State = PlantState<double, kDof>;
  using Vector = Vec<double, kDof>;

  // Attaches 2 N endpoints to `bus` ("drive<j>" with an acceptance filter on its node id,
  // "link<j>" transmit-only; the bus must outlive the rig) and
  // starts at bus.now_us() with the plant at `initial`. If options.validate() fails,
  // config_status() names the field and the rig is inert: it attaches nothing and advance()
  // does nothing (host builders turn that into an exception, see firmware_path.hpp).
  HardwareRig(Bus& bus, const Plant<Model>& plant, const State& initial,
              const HardwareRigOptions<kJoints>& options)
      : HardwareRig(every_joint_on(bus), plant, initial, options) {}
  // Joints on several buses: joint j's drive and link encoder attach to *bus_of_joint[j]
  // (non-null; every bus at the same now_us()). advance() moves every distinct bus in step.
  HardwareRig(const std::array<Bus*, kJoints>& bus_of_joint, const Plant<Model>& plant,
              const State& initial, const HardwareRigOptions<kJoints>& options);
  HardwareRig(const HardwareRig&) = delete;
  HardwareRig& operator=(const HardwareRig&) = delete;

  // Moves the whole rig (and the bus) from now_us() to now_us() + dt_us; see the file comment.
  void advance(std::uint64_t dt_us);

  // Engaged: the plant is frozen at its current state (step (c) is skipped) while the bus,
  // drives and encoders keep running, so a firmware can boot and arm the drives against an arm
  // sitting on its brakes and release it at the exact initial state. A modelling device, not a
  // brake model: the held state keeps its velocities, and the drives' torques act on nothing.
  void set_brake(bool engaged) { braked_ = engaged; }
  // The external link-side torque (Plant::step's tau_ext) held from now on; initially zero.
  void set_external_torque(const Vector& tau_ext_Nm) { external_Nm_ = tau_ext_Nm; }
  bool braked() const { return braked_; }

  const ConfigStatus& config_status() const { return config_; }
  const State& state() const { return state_; }
  std::uint64_t now_us() const { return now_us_; }
  const Plant<Model>& plant() const { return plant_; }
  // j < kJoints, on a rig whose config_status() is ok and whose drives speak that protocol.
  SimDrive& drive(std::size_t j) { return *drives_[j]; }
  const SimDrive& drive(std::size_t j) const { return *drives_[j]; }
  SimCia402Drive& cia402_drive(std::size_t j) { return *cia402_drives_[j]; }
  const SimCia402Drive& cia402_drive(std::size_t j) const { return *cia402_drives_[j]; }
  // Either protocol: reboot drive j now, or raise a drive error (an ODrive axis error bit, a
  // CiA 402 EMCY code).
  void reboot_drive(std::size_t j) {
    if (drives_[j]) drives_[j]->reboot();
    if (cia402_drives_[j]) cia402_drives_[j]->reboot();
  }
  bool drive_armed(std::size_t j) const {
    return drives_[j] ? drives_[j]->armed() : cia402_drives_[j] && cia402_drives_[j]->armed();
  }
  SimLinkEncoder& encoder(std::size_t j) { return *encoders_[j]; }
  const SimLinkEncoder& encoder(std::size_t j) const { return *encoders_[j]; }
  // Joint-side torques the drives apply now (before the plant's own saturation).
  Vector applied_torque_Nm() const;
  const HardwareRigOptions<kJoints>& options() const { return options_; }

 private:
  void publish_all(std::uint64_t at_us);
  static std::array<Bus*, kJoints> every_joint_on(Bus& bus) {
    std::array<Bus*, kJoints> a{};
    a.fill(&bus);
    return a;
  }
  void advance_buses(std::uint64_t to_us) {
    for (std::size_t i = 0; i < bus_count_; ++i) buses_[i]->advance_to(to_us);
  }
  SimCia402DriveOptions cia402_options(std::size_t j) const {
    SimCia402DriveOptions o;
    const SimDriveOptions& d = options_.drives[j];
    o.conversion = d.conversion;
    o.torque_limit_Nm = d.torque_limit_Nm;
    o.heartbeat_period_us = d.heartbeat_period_us;
    o.rpdo_timeout_us = d.watchdog_timeout_us;
    o.boot_time_us = d.boot_time_us;
    o.torque_scale = options_.cia402[j].torque;
    o.encoder_scale = options_.cia402[j].encoder;
    o.factory_defaults = options_.cia402_sdo_boot;
    o.faults = options_.cia402_faults[j];
    return o;
  }

  std::array<Bus*, kJoints> buses_{};  // the distinct buses, [0, bus_count_)
  std::size_t bus_count_ = 0;
  Plant<Model> plant_;
  State state_;
  HardwareRigOptions<kJoints> options_;
  ConfigStatus config_;
  std::array<std::optional<SimDrive>, kJoints> drives_;
  std::array<std::optional<SimCia402Drive>, kJoints> cia402_drives_;
  std::array<std::optional<SimLinkEncoder>, kJoints> encoders_;
  std::uint64_t now_us_;
  bool braked_ = false;
  Vector external_Nm_ = Vector::Zero();
};

template <FlexibleJointModel Model, class Bus>
HardwareRig<Model, Bus>::HardwareRig(const std::array<Bus*, kJoints>& bus_of_joint,
                                     const Plant<Model>& plant, const State& initial,
                                     const HardwareRigOptions<kJoints>& options)
    : plant_(plant),
      state_(initial),
      options_(options),
      config_(options_.validate()),
      now_us_(bus_of_joint[0]->now_us()) {
  for (Bus* b : bus_of_joint) {
    std::size_t i = 0;
    while (i < bus_count_ && buses_[i] != b) ++i;
    if (i == bus_count_) buses_[bus_count_++] = b;
    if (config_.ok() && b->now_us() != now_us_)
      config_ = {ConfigError::kOutOfRange, "rig buses (not at the same time)"};
  }
  if (!config_.ok()) return;
  for (std::size_t j = 0; j < kJoints; ++j) {
    // An ODrive's controller accepts only its own node's ids (it filters on the node id); a
    // CiA 402 drive hears the whole bus (NMT and SYNC are broadcasts) and ignores other nodes;
    // a link encoder listens to nothing. Only the firmware's endpoint sees the whole bus.
    Bus& bus = *bus_of_joint[j];
    const std::uint8_t node = options_.layout.drive_node_ids[j];
    auto& drive_ep = bus.attach(kRigDriveEndpointNames[j]);
    auto& link_ep = bus.attach(kRigLinkEndpointNames[j]);
    bus.set_receive_enabled(link_ep, false);
    if (options_.drive_protocol == DriveProtocol::kCia402) {
      cia402_drives_[j].emplace(drive_ep, node, cia402_options(j), now_us_);
    } else {
      bus.set_acceptance_filter(
          drive_ep, std::uint32_t{node} << protocol::odrive::kNodeShift,
          std::uint32_t{protocol::odrive::kMaxNodeId} << protocol::odrive::kNodeShift);
      drives_[j].emplace(drive_ep, node, options_.drives[j], now_us_);
    }
    encoders_[j].emplace(link_ep, options_.layout.link_encoders[j], options_.link_encoders[j],
                         now_us_);
  }
  publish_all(now_us_);
  advance_buses(now_us_);
}

template <FlexibleJointModel Model, class Bus>
typename HardwareRig<Model, Bus>::Vector HardwareRig<Model, Bus>::applied_torque_Nm() const {
  Vector tau = Vector::Zero();
  if (!config_.ok()) return tau;
  for (std::size_t j = 0; j < kJoints; ++j)
    tau(static_cast<Eigen::Index>(j)) = drives_[j] ? drives_[j]->applied_joint_torque_Nm()
                                                   : cia402_drives_[j]->applied_joint_torque_Nm();
  return tau;
}

template <FlexibleJointModel Model, class Bus>
void HardwareRig<Model, Bus>::publish_all(std::uint64_t at_us) {
  for (std::size_t j = 0; j < kJoints; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    if (drives_[j]) drives_[j]->publish_due(at_us, state_.qm_rad(i), state_.dqm_rad_s(i));
    else cia402_drives_[j]->publish_due(at_us, state_.qm_rad(i), state_.dqm_rad_s(i));
    encoders_[j]->publish_due(at_us, state_.ql_rad(i), state_.dql_rad_s(i));
  }
}

template <FlexibleJointModel Model, class Bus>
void HardwareRig<Model, Bus>::advance(std::uint64_t dt_us) {
  if (!config_.ok()) return;
  const std::uint64_t t0 = now_us_;
  const std::uint64_t n = options_.plant_substeps;
  for (std::uint64_t k = 0; k < n; ++k) {
    const std::uint64_t begin_us = t0 + dt_us * k / n;
    const std::uint64_t end_us = t0 + dt_us * (k + 1) / n;
    advance_buses(begin_us);
    for (std::size_t j = 0; j < kJoints; ++j) {
      if (drives_[j]) drives_[j]->process_rx(begin_us);
      else cia402_drives_[j]->process_rx(begin_us);
    }
    if (end_us > begin_us && !braked_) {
      // us / 1e6 is the correctly rounded step, the same double as the direct path's
      // period_s / plant_substeps for the usual values (0.001 / 10 == 100 / 1e6).
      const double h_s = static_cast<double>(end_us - begin_us) / 1e6;
      state_ = plant_.step(state_, applied_torque_Nm(), h_s, external_Nm_);
    }
    now_us_ = end_us;
    // The bus must be at end_us before the nodes send, so their frames are ready at end_us;
    // the second call moves them on (on the ideal wire: delivers them at end_us).
    advance_buses(end_us);
    publish_all(end_us);
    advance_buses(end_us);
  }
}

extern template class HardwareRig<OneLinkArm<double>, SimCanBus>;
extern template class HardwareRig<TwoLinkPlanarArm<double>, SimCanBus>;

}  // namespace fj::sim
