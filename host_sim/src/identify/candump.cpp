#include "fj/sim/identify/candump.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>

#include "fj/protocol/cia402.hpp"
#include "fj/protocol/drive_conversion.hpp"
#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/protocol/odrive_cansimple.hpp"
#include "fj/sim/hil/candump_log.hpp"

namespace fj::sim::identify {

namespace {

// Walks a candump -L file: calls on_frame(lf, line_no, fail) for every classic 11-bit data frame,
// in order, after skipping blank lines and CAN FD, extended and error frames. A line that is not
// a candump line, or a call of fail(why), throws LogError naming the file and the line.
template <class OnFrame>
void for_each_candump_frame(std::istream& in, const std::string& path, OnFrame&& on_frame) {
  std::string line;
  std::size_t line_no = 0;
  const auto fail = [&](const std::string& why) {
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
    if (lf.frame.is_extended() || lf.frame.is_error()) continue;
    on_frame(lf, line_no, fail);
  }
}

// Joint j's link angle from its encoder frame f, unwrapped against the joint's previous one. A
// rejected frame is fail(why) with the reason.
struct LinkUnwrap {
  std::vector<double> last_rad;
  std::vector<bool> seen;
  explicit LinkUnwrap(std::size_t n) : last_rad(n, 0.0), seen(n, false) {}
  template <class Fail>
  double angle_rad(const hal::CanFrame& f, std::size_t j, const protocol::link::LinkEncoderConfig& cfg, Fail&& fail) {
    const auto d = protocol::link::decode_link_encoder_state(f, cfg);
    if (!d.ok()) fail("link encoder frame of joint " + std::to_string(j + 1) + " rejected: " + protocol::describe(d.reason()));
    constexpr double two_pi = 2 * std::numbers::pi;
    double a = cfg.template position_rad<double>(d.get()->position_counts);
    if (seen[j]) a += two_pi * std::round((last_rad[j] - a) / two_pi);  // unwrap
    seen[j] = true;
    last_rad[j] = a;
    return a;
  }
};

// The layout's joint count; throws unless it gives a drive node, a link encoder and a gear ratio
// per joint.
std::size_t joint_count(const std::string& path, const CandumpLayout& layout) {
  const std::size_t n = layout.drive_node_ids.size();
  if (n == 0 || layout.link_encoders.size() != n || layout.gear_ratio.size() != n)
    throw LogError(path + ": the candump layout needs a drive node, a link encoder and a gear ratio per joint");
  return n;
}

// The log of rows laid out as t, ql..., qm..., tau... (n joints).
template <class Rows>
JointLog joint_log_from_rows(const Rows& m, std::size_t n) {
  JointLog log;
  const auto N = static_cast<Eigen::Index>(n);
  log.t_s = m.col(0);
  log.ql_rad = m.middleCols(1, N);
  log.qm_rad = m.middleCols(1 + N, N);
  log.tau_Nm = m.middleCols(1 + 2 * N, N);
  return log;
}

}  // namespace

CandumpLayout CandumpLayout::firmware_path(int joints, double gear_ratio, std::uint32_t motor_counts_per_rev,
                                           std::uint32_t rated_torque_mNm, std::uint32_t link_counts_per_rev,
                                           CandumpProtocol protocol) {
  CandumpLayout l;
  l.protocol = protocol;
  for (int j = 0; j < joints; ++j) {
    // As fj-sim's firmware path numbers them: CANopen nodes from 1, CANSimple nodes from 0.
    l.drive_node_ids.push_back(static_cast<std::uint8_t>(protocol == CandumpProtocol::kCia402 ? j + 1 : j));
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
  const std::size_t n = joint_count(path, layout);
  if (layout.rated_torque_mNm == 0 || layout.motor_counts_per_rev == 0)
    throw LogError(path + ": the candump layout needs the drives' rated torque and encoder counts per rev");
  std::ifstream in(path);
  if (!in) throw LogError(path + ": cannot open the candump");
  const double two_pi = 2 * std::numbers::pi;
  std::vector<std::optional<double>> tau(n), qm(n), ql(n), tau_at_sync(n);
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
  std::size_t syncs = 0;
  LinkUnwrap link(n);
  for_each_candump_frame(in, path, [&](const hil::LoggedFrame& lf, std::size_t line_no, const auto& fail) {
    const hal::CanFrame& f = lf.frame;
    const double t = static_cast<double>(lf.time_us) * 1e-6;
    if (f.id == co::kCobIdSync) {
      close_row();
      ++syncs;
      sync_t = t;
      sync_line = line_no;
      tau_at_sync = tau;
      return;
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
        ql[j] = link.angle_rad(f, j, layout.link_encoders[j], fail);
      }
    }
  });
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
  return joint_log_from_rows(m, n);
}

JointLog read_candump_cansimple(const std::string& path, const CandumpLayout& layout, Eigen::Index min_samples) {
  namespace od = protocol::odrive;
  const std::size_t n = joint_count(path, layout);
  std::vector<protocol::DriveConversion<double>> conv(n);
  for (std::size_t j = 0; j < n; ++j) {
    if (layout.drive_node_ids[j] > od::kMaxNodeId)
      throw LogError(path + ": joint " + std::to_string(j + 1) + ": CANSimple node ids are 0..63");
    conv[j].gear_ratio = layout.gear_ratio[j];
    if (!conv[j].validate().ok()) throw LogError(path + ": the candump layout's gear ratio must be finite and not 0");
  }
  std::ifstream in(path);
  if (!in) throw LogError(path + ": cannot open the candump");
  std::vector<std::optional<double>> qm(n), ql(n), tau_held(n), tick_tau(n), qm_at(n), ql_at(n);
  // Whether a joint's position frame arrived since the last tick opened (else it was lost, or the
  // drive reports slower than the loop ticks), at the tick and per row (ql..., qm...).
  std::vector<char> qm_new(n, 0), ql_new(n, 0), qm_new_at(n, 0), ql_new_at(n, 0), fresh;
  std::vector<double> rows;  // t, ql..., qm..., tau...
  std::vector<std::size_t> row_lines;  // the line of each row's first Set_Input_Torque
  bool tick_open = false;
  std::optional<std::int64_t> first_us;
  double tick_t = 0;
  std::size_t tick_line = 0, commands = 0;
  auto close_tick = [&] {
    if (!tick_open) return;
    tick_open = false;
    for (std::size_t j = 0; j < n; ++j)
      if (tick_tau[j]) tau_held[j] = tick_tau[j];  // else the drive holds its last torque
    tick_tau.assign(n, std::nullopt);
    for (std::size_t j = 0; j < n; ++j)
      if (!tau_held[j] || !qm_at[j] || !ql_at[j]) return;
    rows.push_back(tick_t);
    row_lines.push_back(tick_line);
    fresh.insert(fresh.end(), ql_new_at.begin(), ql_new_at.end());
    fresh.insert(fresh.end(), qm_new_at.begin(), qm_new_at.end());
    for (const auto* v : {&ql_at, &qm_at, &tau_held})
      for (std::size_t j = 0; j < n; ++j) rows.push_back(*(*v)[j]);
  };
  LinkUnwrap link(n);
  for_each_candump_frame(in, path, [&](const hil::LoggedFrame& lf, std::size_t line_no, const auto& fail) {
    const hal::CanFrame& f = lf.frame;
    if (!first_us) first_us = lf.time_us;
    // Seconds from the first frame (a candump's epoch seconds would leave 2.4e-7 s of rounding).
    const double t = static_cast<double>(lf.time_us - *first_us) * 1e-6;
    for (std::size_t j = 0; j < n; ++j) {
      const std::uint8_t node = layout.drive_node_ids[j];
      if (f.id == od::can_id(node, od::Cmd::kSetInputTorque)) {
        const auto d = od::decode_set_input_torque(f);
        if (!d.ok()) fail("Set_Input_Torque of node " + std::to_string(node) + " rejected: " + protocol::describe(d.reason()));
        if (tick_open && tick_tau[j]) close_tick();  // this drive's next command: the next tick
        if (!tick_open) {
          tick_open = true;
          tick_t = t;
          tick_line = line_no;
          qm_at = qm;
          ql_at = ql;
          qm_new_at = qm_new;
          ql_new_at = ql_new;
          qm_new.assign(n, 0);
          ql_new.assign(n, 0);
        }
        tick_tau[j] = conv[j].joint_torque_Nm(*d.get());
        ++commands;
        bool all = true;
        for (std::size_t k = 0; k < n; ++k) all = all && tick_tau[k].has_value();
        if (all) close_tick();
      } else if (f.id == od::can_id(node, od::Cmd::kGetEncoderEstimates)) {
        const auto d = od::decode_encoder_estimates(f);
        if (!d.ok()) fail("Get_Encoder_Estimates of node " + std::to_string(node) + " rejected: " + protocol::describe(d.reason()));
        qm[j] = conv[j].joint_position_rad(d.get()->position_rev);
        qm_new[j] = 1;
      } else if (f.id == protocol::link::state_can_id(layout.link_encoders[j].node_id)) {
        ql[j] = link.angle_rad(f, j, layout.link_encoders[j], fail);
        ql_new[j] = 1;
      }
    }
  });
  close_tick();
  if (commands == 0) throw LogError(path + ": no Set_Input_Torque of the configured drives: not a CANSimple run of this arm");
  const std::size_t width = 1 + 3 * n;
  const auto samples = static_cast<Eigen::Index>(rows.size() / width);
  if (samples < std::max<Eigen::Index>(min_samples, 2))
    throw LogError(path + ": too short: " + std::to_string(samples) + " complete ticks, at least " +
                   std::to_string(std::max<Eigen::Index>(min_samples, 2)) + " needed");
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> m(
      rows.data(), samples, static_cast<Eigen::Index>(width));
  // The ticks on a fixed period: a tick's commands go out some microseconds after it, and a lost
  // first command moves its row to the next drive's (a frame time later, 5 % to 10 % of a 1 ms
  // period at 1 Mbit/s). A step more than a quarter off the median step (a tick without a
  // command, a loop rate that varies) is refused; the rows are then put on the mean period.
  std::vector<double> steps;
  for (Eigen::Index k = 1; k < samples; ++k) steps.push_back(m(k, 0) - m(k - 1, 0));
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  const double median = steps[steps.size() / 2];
  for (Eigen::Index k = 1; k < samples; ++k) {
    const double step = m(k, 0) - m(k - 1, 0);
    if (!(median > 0) || !(std::abs(step - median) <= 0.25 * median))
      throw LogError(path + ": line " + std::to_string(row_lines[static_cast<std::size_t>(k)]) + ": tick " +
                     std::to_string(step) + " s after the last complete one, median " + std::to_string(median) +
                     " s (the zero-phase filter needs a fixed rate: a tick without a command, or a loop rate that varies)");
  }
  const double t0 = m(0, 0), dt = (m(samples - 1, 0) - t0) / double(samples - 1);
  for (Eigen::Index k = 0; k < samples; ++k) m(k, 0) = double(k) * dt;  // 0 at the first complete tick
  // A position whose frame did not come that tick is interpolated linearly between the rows
  // whose frames did (held after the last one). Held, a 1 % loss put a step of v dt into 1 % of
  // the samples: on the 3-joint arm over CANSimple (4 s, three_joint-excite-cia402's hardware) K
  // of joint 1 came out 1.1 % low and J 2.1 % high; interpolated, -0.05 % and +0.03 %, as without
  // loss. The torque is held: the drive holds it.
  for (Eigen::Index c = 0; c < 2 * static_cast<Eigen::Index>(n); ++c) {
    auto is_fresh = [&](Eigen::Index k) { return fresh[static_cast<std::size_t>(k * 2 * static_cast<Eigen::Index>(n) + c)] != 0; };
    Eigen::Index last = is_fresh(0) ? 0 : -1;
    for (Eigen::Index k = 1; k < samples; ++k) {
      if (!is_fresh(k)) continue;
      if (last >= 0 && k - last > 1)
        for (Eigen::Index i = last + 1; i < k; ++i)
          m(i, 1 + c) = m(last, 1 + c) + (m(k, 1 + c) - m(last, 1 + c)) * double(i - last) / double(k - last);
      last = k;
    }
  }
  return joint_log_from_rows(m, n);
}

JointLog read_candump(const std::string& path, const CandumpLayout& layout, Eigen::Index min_samples) {
  return layout.protocol == CandumpProtocol::kCanSimple ? read_candump_cansimple(path, layout, min_samples)
                                                        : read_candump_cia402(path, layout, min_samples);
}

}  // namespace fj::sim::identify
