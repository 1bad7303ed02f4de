#include "fj/sim/identify/candump.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>

#include "fj/protocol/cia402.hpp"
#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/sim/hil/candump_log.hpp"

namespace fj::sim::identify {

CandumpLayout CandumpLayout::firmware_path(int joints, double gear_ratio, std::uint32_t motor_counts_per_rev,
                                           std::uint32_t rated_torque_mNm, std::uint32_t link_counts_per_rev) {
  CandumpLayout l;
  for (int j = 0; j < joints; ++j) {
    l.drive_node_ids.push_back(static_cast<std::uint8_t>(j + 1));
    protocol::link::LinkEncoderConfig e;
    e.node_id = static_cast<std::uint8_t>(protocol::link::kFirstNodeId + j);
    e.counts_per_rev = link_counts_per_rev;
    e.min_position_counts = 0;
    e.max_position_counts = static_cast<std::int32_t>(link_counts_per_rev - 1);
    e.zero_offset_counts = static_cast<std::int32_t>(link_counts_per_rev / 2);
    l.link_encoders.push_back(e);
    l.gear_ratio.push_back(gear_ratio);
  }
  l.motor_counts_per_rev = motor_counts_per_rev;
  l.rated_torque_mNm = rated_torque_mNm;
  return l;
}

JointLog read_candump_cia402(const std::string& path, const CandumpLayout& layout, Eigen::Index min_samples) {
  namespace co = protocol::cia402;
  const std::size_t n = layout.drive_node_ids.size();
  if (n == 0 || layout.link_encoders.size() != n || layout.gear_ratio.size() != n)
    throw LogError(path + ": the candump layout needs a drive node, a link encoder and a gear ratio per joint");
  if (layout.rated_torque_mNm == 0 || layout.motor_counts_per_rev == 0)
    throw LogError(path + ": the candump layout needs the drives' rated torque and encoder counts per rev");
  std::ifstream in(path);
  if (!in) throw LogError(path + ": cannot open the candump");
  const double two_pi = 2 * std::numbers::pi;
  std::vector<std::optional<double>> tau(n), qm(n), ql(n), tau_at_sync(n);
  std::vector<double> last_link_rad(n, 0.0);
  std::vector<bool> link_seen(n, false);
  std::vector<double> rows;  // t, ql..., qm..., tau...
  std::optional<double> sync_t;
  std::size_t sync_line = 0;
  std::vector<std::size_t> row_lines;  // the SYNC line of each row
  auto close_row = [&] {
    if (!sync_t) return;
    for (std::size_t j = 0; j < n; ++j)
      if (!tau_at_sync[j] || !qm[j] || !ql[j]) return;
    rows.push_back(*sync_t);
    row_lines.push_back(sync_line);
    for (const auto* v : {&ql, &qm, &tau_at_sync})
      for (std::size_t j = 0; j < n; ++j) rows.push_back(*(*v)[j]);
  };
  std::string line;
  std::size_t line_no = 0;
  std::size_t syncs = 0;
  auto fail = [&](const std::string& why) {
    throw LogError(path + ": line " + std::to_string(line_no) + ": " + why);
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    hil::LoggedFrame lf;
    std::string why;
    if (!hil::parse_candump_line(line, lf, why)) {
      if (why == "CAN FD") continue;
      fail(why + " (expected a candump -L line: '(SECONDS.MICROS) IFACE ID#DATA')");
    }
    const hal::CanFrame& f = lf.frame;
    if (f.is_extended() || f.is_error()) continue;
    const double t = static_cast<double>(lf.time_us) * 1e-6;
    if (f.id == co::kCobIdSync) {
      close_row();
      ++syncs;
      sync_t = t;
      sync_line = line_no;
      tau_at_sync = tau;
      continue;
    }
    for (std::size_t j = 0; j < n; ++j) {
      const std::uint8_t node = layout.drive_node_ids[j];
      if (f.id == co::cob_id_rpdo1(node)) {
        const auto d = co::decode_rpdo1(f);
        if (!d.ok()) fail("RPDO1 of node " + std::to_string(node) + " rejected: " + protocol::describe(d.reason()));
        tau[j] = d.get()->target_torque_permille * (layout.rated_torque_mNm * 1e-6) * layout.gear_ratio[j];
      } else if (f.id == co::cob_id_tpdo2(node)) {
        const auto d = co::decode_tpdo2(f);
        if (!d.ok()) fail("TPDO2 of node " + std::to_string(node) + " rejected: " + protocol::describe(d.reason()));
        qm[j] = d.get()->position_counts / double(layout.motor_counts_per_rev) * two_pi / layout.gear_ratio[j];
      } else if (f.id == protocol::link::state_can_id(layout.link_encoders[j].node_id)) {
        const auto d = protocol::link::decode_link_encoder_state(f, layout.link_encoders[j]);
        if (!d.ok()) fail("link encoder frame of joint " + std::to_string(j + 1) + " rejected: " + protocol::describe(d.reason()));
        double a = layout.link_encoders[j].template position_rad<double>(d.get()->position_counts);
        if (link_seen[j]) a += two_pi * std::round((last_link_rad[j] - a) / two_pi);  // unwrap
        link_seen[j] = true;
        last_link_rad[j] = a;
        ql[j] = a;
      }
    }
  }
  close_row();
  if (syncs == 0) throw LogError(path + ": no SYNC frame (0x080): not a CiA 402 run with the loop as SYNC producer");
  const std::size_t width = 1 + 3 * n;
  const auto samples = static_cast<Eigen::Index>(rows.size() / width);
  if (samples < min_samples)
    throw LogError(path + ": too short: " + std::to_string(samples) + " complete SYNC periods, at least " +
                   std::to_string(min_samples) + " needed");
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> m(
      rows.data(), samples, static_cast<Eigen::Index>(width));
  const double dt = samples > 1 ? (m(samples - 1, 0) - m(0, 0)) / double(samples - 1) : 0.0;
  for (Eigen::Index k = 1; k < samples; ++k) {
    const double step = m(k, 0) - m(k - 1, 0);
    if (!(step > 0) || std::abs(step - dt) > 0.01 * dt)
      throw LogError(path + ": line " + std::to_string(row_lines[static_cast<std::size_t>(k)]) + ": SYNC " +
                     std::to_string(step) + " s after the last complete period, mean " + std::to_string(dt) +
                     " s (the zero-phase filter needs a fixed rate)");
  }
  JointLog log;
  const auto N = static_cast<Eigen::Index>(n);
  log.t_s = m.col(0);
  log.ql_rad = m.middleCols(1, N);
  log.qm_rad = m.middleCols(1 + N, N);
  log.tau_Nm = m.middleCols(1 + 2 * N, N);
  return log;
}

}  // namespace fj::sim::identify
