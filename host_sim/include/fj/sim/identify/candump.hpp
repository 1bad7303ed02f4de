#pragma once
// An identification log from a candump of the bus (`candump -L`: "(SECONDS.MICROS) IFACE ID#DATA",
// fj/sim/hil/candump_log.hpp) of a run with CiA 402 or ODrive (CANSimple) drives, decoded by the
// project's decoders (fj/protocol/cia402.hpp, fj/protocol/odrive_cansimple.hpp,
// fj/protocol/link_encoder_frame.hpp). Host only.
//
// CiA 402: one row per SYNC (the firmware is the SYNC producer, so a candump on its interface has every
// SYNC): t the SYNC's timestamp; tau_i the target torque of node i's last RPDO1 before that SYNC
// (the drive applies it at the SYNC) in N m at the joint; qm_i the position of node i's first
// TPDO2 after the SYNC (the drive samples at the SYNC) in rad at the joint; ql_i the last link
// encoder frame of joint i before the next SYNC, unwrapped across the encoder's turn. A value
// whose frame was lost holds the previous one. Rows before every joint has all three are left
// out.
//
// CANSimple (no SYNC: the loop's commands are its clock): one row per loop tick, the tick being
// the loop's Set_Input_Torque frames, one per drive (a drive's second command starts the next
// tick; a lost one holds the drive's previous torque, as the drive does). t the time of the
// tick's first Set_Input_Torque, from 0 at the first complete tick, put on the log's mean period (a step between ticks more than a
// quarter off the median step, as a tick with no command at all, is refused naming the line);
// tau_i node i's torque in
// N m at the joint (motor side times the gear ratio); qm_i the position of node i's last
// Get_Encoder_Estimates before the tick, in rad at the joint; ql_i the last link encoder frame
// before the tick, unwrapped. These are the values the loop computed that tick's torque from. A
// position whose frame did not come in a tick (lost, or a drive reporting slower than the loop)
// is interpolated linearly between the ticks that have one; the torque of a lost command is held.
#include <cstdint>
#include <string>
#include <vector>

#include "fj/protocol/link_encoder_config.hpp"
#include "fj/sim/identify/log.hpp"

namespace fj::sim::identify {

enum class CandumpProtocol { kCia402, kCanSimple };

struct CandumpLayout {
  CandumpProtocol protocol = CandumpProtocol::kCia402;
  std::vector<std::uint8_t> drive_node_ids;                      // the drive's node of each joint
  std::vector<protocol::link::LinkEncoderConfig> link_encoders;  // each joint's link encoder
  std::vector<double> gear_ratio;                                // motor rev per joint rev
  std::uint32_t motor_counts_per_rev = 131072;                   // CiA 402: the drive's encoder (0x608F)
  std::uint32_t rated_torque_mNm = 0;                            // CiA 402: the drive's 0x6076, motor side

  // fj-sim's firmware path: CiA 402 nodes 1..N (CANSimple nodes 0..N-1), link encoders 0x20..
  // single-turn with zero at half a turn.
  static CandumpLayout firmware_path(int joints, double gear_ratio, std::uint32_t motor_counts_per_rev,
                                     std::uint32_t rated_torque_mNm, std::uint32_t link_counts_per_rev,
                                     CandumpProtocol protocol = CandumpProtocol::kCia402);
};

// Throws LogError naming the file and line: a line that is not a candump -L frame, a frame of a
// configured node that its decoder rejects, no SYNC, or fewer than `min_samples` rows.
JointLog read_candump_cia402(const std::string& path, const CandumpLayout& layout, Eigen::Index min_samples = 200);

// Throws LogError naming the file and line: a line that is not a candump -L frame, an encoder
// estimate or torque command of a configured node, or a link encoder frame, that its decoder
// rejects (a NaN included), no Set_Input_Torque, ticks that are not on a fixed period, or fewer
// than `min_samples` rows.
JointLog read_candump_cansimple(const std::string& path, const CandumpLayout& layout, Eigen::Index min_samples = 200);

// The reader of layout.protocol.
JointLog read_candump(const std::string& path, const CandumpLayout& layout, Eigen::Index min_samples = 200);

}  // namespace fj::sim::identify
