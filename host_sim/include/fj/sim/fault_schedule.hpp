#pragma once
// The scenario's `faults` (FaultSpec) applied to a HardwareRig, in run ticks: the one place
// where fj-sim's firmware path and fj-plant (lockstep and real time) turn a fault time into an
// action, so the same scenario file injects the same fault on the same tick in both.
//
// Contract: call apply(run_tick) once per control period, after that period's firmware tick
// (its commands are on the bus) and before the rig advances; run_tick 0 is the tick that
// entered Run; a repeated or earlier run_tick does nothing. A fault at at_s fires on run_tick == round(at_s / period_s). The malformed frame
// is sent from `injector`, an endpoint attached after the rig with receiving disabled (attach
// order decides arbitration ties, so both paths attach it at the same place).
// faults.random adds a repeatable list of random faults (RandomFaultStream, below), applied the
// same way and recorded in injected() as the fixed ones.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fj/hal/can_frame.hpp"
#include "fj/protocol/cia402.hpp"
#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/protocol/odrive_cansimple.hpp"
#include "fj/sim/hardware_rig.hpp"
#include "fj/sim/scenario.hpp"

namespace fj::sim {

// The injected malformed frame: drive 0's feedback with DLC 4 (the decoder wants 8), as a
// miswired or misconfigured node would send it: CANSimple Get_Encoder_Estimates, or CiA 402 TPDO2.
inline hal::CanFrame malformed_encoder_estimates(std::uint8_t drive_node,
                                                 DriveProtocol speaks = DriveProtocol::kCanSimple) {
  hal::CanFrame f;
  f.id = speaks == DriveProtocol::kCia402
             ? protocol::cia402::cob_id_tpdo2(drive_node)
             : (std::uint32_t{drive_node} << protocol::odrive::kNodeShift) |
                   static_cast<std::uint32_t>(protocol::odrive::Cmd::kGetEncoderEstimates);
  f.dlc = 4;
  return f;
}

// splitmix64 (Steele, Lea, Flood 2014): the random faults' generator, in plain 64-bit integer
// arithmetic so the fault list is the same with every compiler and standard library.
class FaultRng {
 public:
  explicit FaultRng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in 0..n-1 (n >= 1; the modulo bias is below n / 2^64).
  std::uint64_t below(std::uint64_t n) { return next() % n; }

 private:
  std::uint64_t s_;
};

enum class RandomFaultKind { kLossBurst, kDriveReboot, kGarbageFrames };
inline const char* describe(RandomFaultKind k) {
  switch (k) {
    case RandomFaultKind::kLossBurst: return "loss_burst";
    case RandomFaultKind::kDriveReboot: return "drive_reboot";
    case RandomFaultKind::kGarbageFrames: return "garbage_frames";
  }
  return "?";
}

// One random fault: its run tick, kind, joint (drive_reboot), frame count and the seed of the
// frames' ids, lengths and payloads (garbage_frames).
struct RandomFaultEvent {
  std::int64_t run_tick = 0;
  RandomFaultKind kind = RandomFaultKind::kLossBurst;
  int joint = 0;
  int frames = 0;
  std::uint64_t content_seed = 0;
};

// The events of a RandomFaultSpec, in order, generated as they are needed (any run length).
// Gaps: uniform over [round(min_interval_s / T), round(max_interval_s / T)] ticks (at least 1).
class RandomFaultStream {
 public:
  RandomFaultStream(const RandomFaultSpec& spec, double period_s, int joints)
      : spec_(spec), rng_(spec.seed), joints_(joints < 1 ? 1 : joints) {
    min_gap_ = std::max<std::int64_t>(1, std::llround(spec.min_interval_s / period_s));
    max_gap_ = std::max<std::int64_t>(min_gap_, std::llround(spec.max_interval_s / period_s));
    if (spec.loss_burst) kinds_[kinds_n_++] = RandomFaultKind::kLossBurst;
    if (spec.drive_reboot) kinds_[kinds_n_++] = RandomFaultKind::kDriveReboot;
    if (spec.garbage_frames) kinds_[kinds_n_++] = RandomFaultKind::kGarbageFrames;
    draw(0);
  }
  const RandomFaultEvent& next() const { return next_; }
  void pop() { draw(next_.run_tick); }

 private:
  void draw(std::int64_t after) {
    next_.run_tick = after + min_gap_ + static_cast<std::int64_t>(rng_.below(static_cast<std::uint64_t>(max_gap_ - min_gap_ + 1)));
    next_.kind = kinds_[rng_.below(static_cast<std::uint64_t>(kinds_n_))];
    next_.joint = static_cast<int>(rng_.below(static_cast<std::uint64_t>(joints_)));
    next_.frames = 1 + static_cast<int>(rng_.below(static_cast<std::uint64_t>(std::max(1, spec_.max_garbage_frames))));
    next_.content_seed = rng_.next();
  }

  RandomFaultSpec spec_;
  FaultRng rng_;
  int joints_;
  std::int64_t min_gap_ = 1, max_gap_ = 1;
  RandomFaultKind kinds_[3] = {};
  int kinds_n_ = 0;
  RandomFaultEvent next_;
};

// The events with run_tick < until_tick (for tests and for planning a run).
inline std::vector<RandomFaultEvent> random_fault_events(const RandomFaultSpec& spec, double period_s, int joints,
                                                         std::int64_t until_tick) {
  std::vector<RandomFaultEvent> v;
  if (!spec.any()) return v;
  RandomFaultStream s(spec, period_s, joints);
  for (; s.next().run_tick < until_tick; s.pop()) v.push_back(s.next());
  return v;
}

// A garbage frame: a classic data frame with one of the feedback ids the loop decodes from
// joint `joint` (CANSimple: its drive's Heartbeat or Get_Encoder_Estimates, or its link
// encoder's state; CiA 402: its drive's TPDO1, TPDO2, EMCY or heartbeat, or the link encoder's
// state), DLC 0..8, random payload bytes.
template <std::size_t N>
hal::CanFrame garbage_frame(FaultRng& rng, const protocol::BusLayout<N>& layout, DriveProtocol speaks) {
  namespace od = protocol::odrive;
  namespace co = protocol::cia402;
  const std::size_t j = static_cast<std::size_t>(rng.below(N));
  const std::uint8_t node = layout.drive_node_ids[j];
  hal::CanFrame f;
  const std::uint64_t which = rng.below(speaks == DriveProtocol::kCia402 ? 5 : 3);
  if (speaks == DriveProtocol::kCia402) {
    const std::uint32_t ids[4] = {co::cob_id_tpdo1(node), co::cob_id_tpdo2(node), co::cob_id_emcy(node),
                                  co::cob_id_heartbeat(node)};
    f.id = which < 4 ? ids[which] : protocol::link::state_can_id(layout.link_encoders[j].node_id);
  } else {
    const od::Cmd cmds[2] = {od::Cmd::kHeartbeat, od::Cmd::kGetEncoderEstimates};
    f.id = which < 2 ? (std::uint32_t{node} << od::kNodeShift) | static_cast<std::uint32_t>(cmds[which])
                     : protocol::link::state_can_id(layout.link_encoders[j].node_id);
  }
  f.dlc = static_cast<std::uint8_t>(rng.below(9));
  const std::uint64_t bytes = rng.next();
  for (std::size_t b = 0; b < 8; ++b) f.data[b] = b < f.dlc ? static_cast<std::uint8_t>(bytes >> (8 * b)) : std::uint8_t{0};
  return f;
}

class FaultSchedule {
 public:
  FaultSchedule(const FaultSpec& spec, double period_s) : spec_(spec), period_s_(period_s) {}

  bool any() const { return spec_.any(); }

  template <class Model, class Bus, class Endpoint>
  void apply(std::int64_t run_tick, HardwareRig<Model, Bus>& rig, Bus& bus, Endpoint& injector,
             std::uint8_t malformed_node) {
    if (!spec_.any() || run_tick <= last_run_tick_) return;  // once per run tick
    last_run_tick_ = run_tick;
    const double at_s = static_cast<double>(run_tick) * period_s_;
    if (due(spec_.silence_at_s, run_tick)) {
      const auto for_us = static_cast<std::uint64_t>(std::llround(spec_.silence_for_s * 1e6));
      bus.silence(rig.now_us(), rig.now_us() + for_us);
      injected_.push_back({{"fault", "silence"}, {"run_tick", run_tick}, {"at_s", at_s}, {"for_s", spec_.silence_for_s}});
    }
    if (due(spec_.reboot_at_s, run_tick)) {
      rig.reboot_drive(static_cast<std::size_t>(spec_.reboot_drive));
      injected_.push_back({{"fault", "drive_reboot"}, {"joint", spec_.reboot_drive}, {"run_tick", run_tick}, {"at_s", at_s}});
    }
    if (due(spec_.glitch_at_s, run_tick)) {
      rig.encoder(static_cast<std::size_t>(spec_.glitch_encoder)).glitch(static_cast<std::uint32_t>(spec_.glitch_frames));
      injected_.push_back({{"fault", "encoder_glitch"}, {"joint", spec_.glitch_encoder},
                           {"frames", spec_.glitch_frames}, {"run_tick", run_tick}, {"at_s", at_s}});
    }
    if (due(spec_.malformed_at_s, run_tick)) {
      const hal::IoResult r =
          injector.send(malformed_encoder_estimates(malformed_node, rig.options().drive_protocol));
      injected_.push_back({{"fault", "malformed_frame"}, {"run_tick", run_tick}, {"at_s", at_s},
                           {"sent", r == hal::IoResult::kOk}});
    }
    if (!spec_.random.any()) return;
    if (!random_) random_.emplace(spec_.random, period_s_, static_cast<int>(HardwareRig<Model, Bus>::kJoints));
    for (; random_->next().run_tick <= run_tick; random_->pop()) {
      const RandomFaultEvent& e = random_->next();
      if (e.run_tick != run_tick) continue;  // apply() skipped that tick: not injected
      nlohmann::json rec = {{"fault", describe(e.kind)}, {"run_tick", run_tick}, {"at_s", at_s}};
      switch (e.kind) {
        case RandomFaultKind::kLossBurst: {
          const auto for_us = static_cast<std::uint64_t>(std::llround(spec_.random.loss_burst_s * 1e6));
          bus.silence(rig.now_us(), rig.now_us() + for_us);
          rec["for_s"] = spec_.random.loss_burst_s;
          break;
        }
        case RandomFaultKind::kDriveReboot:
          rig.reboot_drive(static_cast<std::size_t>(e.joint));
          rec["joint"] = e.joint;
          break;
        case RandomFaultKind::kGarbageFrames: {
          FaultRng content(e.content_seed);
          nlohmann::json ids = nlohmann::json::array();
          int sent = 0;
          for (int i = 0; i < e.frames; ++i) {
            const hal::CanFrame f = garbage_frame(content, rig.options().layout, rig.options().drive_protocol);
            ids.push_back(f.id);
            if (injector.send(f) == hal::IoResult::kOk) ++sent;
          }
          rec["frames"] = e.frames;
          rec["sent"] = sent;
          rec["ids"] = ids;
          break;
        }
      }
      injected_.push_back(rec);
    }
  }

  // One object per injected fault: {"fault", "run_tick", "at_s", ...}.
  const nlohmann::json& injected() const { return injected_; }

 private:
  bool due(double at_s, std::int64_t run_tick) const {
    return at_s >= 0 && std::llround(at_s / period_s_) == run_tick;
  }

  FaultSpec spec_;
  double period_s_;
  std::optional<RandomFaultStream> random_;
  std::int64_t last_run_tick_ = -1;
  nlohmann::json injected_ = nlohmann::json::array();
};

}  // namespace fj::sim
