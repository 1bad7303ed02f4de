#pragma once
// An identification log from a candump of the bus (`candump -L`: "(SECONDS.MICROS) IFACE ID#DATA",
// fj/sim/hil/candump_log.hpp) of a run with CiA 402 drives, decoded by the project's decoders
// (fj/protocol/cia402.hpp, fj/protocol/link_encoder_frame.hpp). Host only.
//
// One row per SYNC (the firmware is the SYNC producer, so a candump on its interface has every
// SYNC): t the SYNC's timestamp; tau_i the target torque of node i's last RPDO1 before that SYNC
// (the drive applies it at the SYNC) in N m at the joint; qm_i the position of node i's first
// TPDO2 after the SYNC (the drive samples at the SYNC) in rad at the joint; ql_i the last link
// encoder frame of joint i before the next SYNC, unwrapped across the encoder's turn. A value
// whose frame was lost holds the previous one. Rows before every joint has all three are left
// out.
#include <cstdint>
#include <string>
#include <vector>

#include "fj/protocol/link_encoder_config.hpp"
#include "fj/sim/identify/log.hpp"

namespace fj::sim::identify {

struct CandumpLayout {
  std::vector<std::uint8_t> drive_node_ids;                      // CiA 402 node of each joint
  std::vector<protocol::link::LinkEncoderConfig> link_encoders;  // each joint's link encoder
  std::vector<double> gear_ratio;                                // motor rev per joint rev
  std::uint32_t motor_counts_per_rev = 131072;                   // the drive's encoder (0x608F)
  std::uint32_t rated_torque_mNm = 0;                            // the drive's 0x6076, motor side

  // fj-sim's firmware path: nodes 1..N, link encoders 0x20.. single-turn with zero at half a turn.
  static CandumpLayout firmware_path(int joints, double gear_ratio, std::uint32_t motor_counts_per_rev,
                                     std::uint32_t rated_torque_mNm, std::uint32_t link_counts_per_rev);
};

// Throws LogError naming the file and line: a line that is not a candump -L frame, a frame of a
// configured node that its decoder rejects, no SYNC, or fewer than `min_samples` rows.
JointLog read_candump_cia402(const std::string& path, const CandumpLayout& layout, Eigen::Index min_samples = 200);

}  // namespace fj::sim::identify
