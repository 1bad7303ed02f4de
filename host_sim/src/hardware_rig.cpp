// HardwareRig: the reference options, and the host instantiations on SimCanBus (the template
// itself is in hardware_rig.hpp, so the PIL image can instantiate it on StaticCanBus).
#include "fj/sim/hardware_rig.hpp"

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

template class HardwareRig<OneLinkArm<double>, SimCanBus>;
template class HardwareRig<TwoLinkPlanarArm<double>, SimCanBus>;

}  // namespace fj::sim
