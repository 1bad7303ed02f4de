// HardwareRig: construction from HardwareRigOptions and the lockstep advance of hardware_rig.hpp.
#include "fj/sim/hardware_rig.hpp"

#include <stdexcept>
#include <string>

namespace fj::sim {

HardwareRigOptions<2> reference_two_joint_rig_options() {
  HardwareRigOptions<2> o;
  o.layout = protocol::reference_two_joint_layout();
  for (std::size_t j = 0; j < 2; ++j) {
    o.layout.link_encoders[j] = single_turn_link_encoder(o.layout.link_encoders[j].node_id);
    o.link_encoders[j].seed = 0x5EED'0000u + j;
  }
  return o;
}

template <FlexibleJointModel Model>
HardwareRig<Model>::HardwareRig(SimCanBus& bus, const Plant<Model>& plant, const State& initial,
                                const HardwareRigOptions<kJoints>& options)
    : bus_(&bus), plant_(plant), state_(initial), options_(options), now_us_(bus.now_us()) {
  const ConfigStatus status = options_.validate();
  if (!status.ok())
    throw std::invalid_argument(std::string(status.field) + ": " + describe(status.error));
  for (std::size_t j = 0; j < kJoints; ++j) {
    const std::string drive_name = "drive" + std::to_string(j);
    const std::string link_name = "link" + std::to_string(j);
    // A drive's controller accepts only its own node's ids (ODrive filters on the node id);
    // a link encoder listens to nothing. Only the firmware's endpoint sees the whole bus.
    const std::uint8_t node = options_.layout.drive_node_ids[j];
    SimCanEndpoint& drive_ep = bus.attach(drive_name.c_str());
    bus.set_acceptance_filter(
        drive_ep, std::uint32_t{node} << protocol::odrive::kNodeShift,
        std::uint32_t{protocol::odrive::kMaxNodeId} << protocol::odrive::kNodeShift);
    SimCanEndpoint& link_ep = bus.attach(link_name.c_str());
    bus.set_receive_enabled(link_ep, false);
    drives_.push_back(std::make_unique<SimDrive>(drive_ep, node, options_.drives[j], now_us_));
    encoders_.push_back(std::make_unique<SimLinkEncoder>(link_ep, options_.layout.link_encoders[j],
                                                         options_.link_encoders[j], now_us_));
  }
  publish_all(now_us_);
  bus_->advance_to(now_us_);
}

template <FlexibleJointModel Model>
typename HardwareRig<Model>::Vector HardwareRig<Model>::applied_torque_Nm() const {
  Vector tau;
  for (std::size_t j = 0; j < kJoints; ++j)
    tau(static_cast<Eigen::Index>(j)) = drives_[j]->applied_joint_torque_Nm();
  return tau;
}

template <FlexibleJointModel Model>
void HardwareRig<Model>::publish_all(std::uint64_t at_us) {
  for (std::size_t j = 0; j < kJoints; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    drives_[j]->publish_due(at_us, state_.qm_rad(i), state_.dqm_rad_s(i));
    encoders_[j]->publish_due(at_us, state_.ql_rad(i), state_.dql_rad_s(i));
  }
}

template <FlexibleJointModel Model>
void HardwareRig<Model>::advance(std::uint64_t dt_us) {
  const std::uint64_t t0 = now_us_;
  const std::uint64_t n = options_.plant_substeps;
  for (std::uint64_t k = 0; k < n; ++k) {
    const std::uint64_t begin_us = t0 + dt_us * k / n;
    const std::uint64_t end_us = t0 + dt_us * (k + 1) / n;
    bus_->advance_to(begin_us);
    for (auto& d : drives_) d->process_rx(begin_us);
    if (end_us > begin_us && !braked_) {
      // us / 1e6 is the correctly rounded step, the same double as the direct path's
      // period_s / plant_substeps for the usual values (0.001 / 10 == 100 / 1e6).
      const double h_s = static_cast<double>(end_us - begin_us) / 1e6;
      state_ = plant_.step(state_, applied_torque_Nm(), h_s);
    }
    now_us_ = end_us;
    // The bus must be at end_us before the nodes send, so their frames are ready at end_us;
    // the second call moves them on (on the ideal wire: delivers them at end_us).
    bus_->advance_to(end_us);
    publish_all(end_us);
    bus_->advance_to(end_us);
  }
}

template class HardwareRig<OneLinkArm<double>>;
template class HardwareRig<TwoLinkPlanarArm<double>>;

}  // namespace fj::sim
