#pragma once
// The host of a streamed trajectory (trajectory.stream) in fj-sim: samples the scenario's
// trajectory every stream period and sends each waypoint in its own period (index k at
// t = k h), as a planner that streams on time would. `ref` is the firmware's reference, which
// the controller tracks (DesiredTrajectory kind kStreamed).
//   - Direct path: the waypoints are pushed into `ref` (double, no bus).
//   - Firmware path (to_bus): each waypoint goes out as one frame per joint
//     (fj/protocol/waypoint_frame.hpp, binary32 positions) on the sender's bus endpoint; the
//     loop decodes them into `ref` through its WaypointAssembler, as on a real bus.
// Host-only.
#include <cstdint>

#include <nlohmann/json.hpp>

#include "fj/hal/can_bus.hpp"
#include "fj/protocol/waypoint_frame.hpp"
#include "fj/trajectory/desired_trajectory.hpp"
#include "fj/trajectory/streamed_reference.hpp"
#include "fj/trajectory/waypoint_assembler.hpp"

namespace fj::sim {

// The "stream" object of a summary.json: the reference's counters and, when the waypoints came
// as frames, the assembler's. fj-sim and fj-controller write the same keys (check_hil.py
// compares them).
template <int N>
nlohmann::json stream_summary(const StreamedReference<double, N>& ref, double period_s,
                              const WaypointAssembler<double, N>* assembler) {
  const StreamCounters& c = ref.counters();
  nlohmann::json s = {{"period_s", period_s},      {"delay_s", ref.delay_s()},   {"accepted", c.accepted},
                      {"duplicate", c.duplicate},  {"late", c.late},             {"too_early", c.too_early},
                      {"non_finite", c.non_finite}, {"gap_filled", c.gap_filled}, {"held", c.held},
                      {"starved_at_end", ref.starved()}};
  if (assembler != nullptr) {
    const WaypointAssemblyCounters& a = assembler->counters();
    s["frames_taken"] = a.frames;
    s["incomplete"] = a.incomplete;
    s["stale"] = a.stale;
    s["repeated"] = a.repeated;
  }
  return s;
}

template <int N>
struct WaypointSender {
  WaypointSender(const DesiredTrajectory<double, N>& src, const StreamOptions<double>& o)
      : ref(o), source(src), period_s(o.sample_period_s) {}
  StreamedReference<double, N> ref;
  DesiredTrajectory<double, N> source;
  double period_s;
  std::uint32_t next = 0;
  hal::CanBus* bus = nullptr;
  std::uint8_t node_id = protocol::waypoint::kDefaultNodeId;
  std::uint64_t frames_not_sent = 0;  // the endpoint refused them (busy, bus-off)
  const WaypointAssembler<double, N>* assembler = nullptr;  // the loop's, on the firmware path

  // From now on, waypoints leave as frames on `endpoint`.
  void to_bus(hal::CanBus& endpoint, std::uint8_t node) {
    bus = &endpoint;
    node_id = node;
  }

  // Every waypoint whose time is at or before t_s.
  void send_until(double t_s) {
    while (static_cast<double>(next) * period_s <= t_s + 1e-9 * period_s) {
      const Vec<double, N> q = source.sample(static_cast<double>(next) * period_s).q_rad;
      if (bus == nullptr) {
        (void)ref.push(next, q);
      } else {
        for (int j = 0; j < N; ++j) {
          const protocol::waypoint::Waypoint w{static_cast<std::uint8_t>(j), next, static_cast<float>(q(j))};
          if (bus->send(protocol::waypoint::encode(node_id, w)) != hal::IoResult::kOk) ++frames_not_sent;
        }
      }
      ++next;
    }
  }

  nlohmann::json summary() const {
    nlohmann::json s = stream_summary(ref, period_s, bus != nullptr ? assembler : nullptr);
    s["over_bus"] = bus != nullptr;
    if (bus != nullptr) s["frames_not_sent"] = frames_not_sent;
    return s;
  }
};

}  // namespace fj::sim
