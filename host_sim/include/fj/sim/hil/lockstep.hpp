#pragma once
// Lockstep HIL over SocketCAN (docs/hil.md): fj-plant is the clock master, fj-controller runs
// exactly one firmware tick per SYNC, and neither reads a wall clock for anything but bounding
// its waits. Period k:
//   1. fj-plant sends the frames its simulated nodes delivered during period k-1, then SYNC(k);
//   2. fj-controller reads up to SYNC(k) (the frames before it are tick k's input), runs
//      FirmwareLoop::tick(k), sends its commands, then TICK_DONE(k, loop state);
//   3. fj-plant reads up to TICK_DONE(k), puts the commands on its simulated bus at the rig's
//      time, applies the faults due, and advances the rig one period.
// SocketCAN keeps the frames of one sender in order on an interface, so "the frames before the
// marker" is exact. The sequence is that of fj-sim's firmware path (firmware_path.hpp), which is
// why the two agree tick for tick.
//
// Frames (docs/can/flexjoint.dbc):
//   SYNC    0x080, DLC 1: counter = k mod 240 + 1 (the CiA 301 SYNC with its counter).
//   REPORT  0x7F0, DLC 6: bytes 0-3 tick k (uint32 LE), byte 4 fj::LoopState after the tick,
//           byte 5 kind: 0 TICK_DONE(k); 1 READY (the controller is listening: sent every
//           100 ms until SYNC(0) arrives); 2 BYE (after tick k's commands and the parting
//           zero-torque and idle frames: the controller has stopped).
// Start-up: the plant sends nothing until a READY, so no SYNC is lost to a controller that is
// not bound yet and none is sent twice. End: the controller's BYE; the plant then advances a
// few more periods so its drives act on the parting frames, writes its files and exits 0.
// 0x080 is also CANSimple node 4's command 0 (Get_Version, DLC 8, which the firmware never
// requests): the controller takes only a DLC-1 frame on 0x080 for the SYNC and passes every other
// frame on that id to the loop, so a drive on node 4 (the 5th joint of a 7-joint arm) runs in
// lockstep. 0x7F0 is above every link encoder id (<= 0x7DF) and below no drive's but node 0x3F's:
// lockstep refuses a layout with a drive on node 0x3F (check_lockstep_layout).
//
// Several buses (hardware.bus_of_joint; one interface each, in bus order): bus 0's SYNC is the
// clock; the plant ends period k's frames on every other bus with a SYNC(k) too, and the
// controller ends tick k's frames on every bus with its REPORT, so each side reads each bus up
// to its marker ("the frames before the marker" stays exact per interface; nothing depends on
// the order of frames across interfaces). READY goes on bus 0 only; BYE on every bus.
// Waits: every read is poll() with a deadline; a peer that stops answering ends the run within
// the timeout (default 2 s) with a clear error. Host-only (system calls, no heap on the path).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fj/hal/can_bus.hpp"
#include "fj/hal/can_frame.hpp"
#include "fj/hal/socketcan/socket_can_bus.hpp"
#include "fj/loop/supervisor.hpp"
#include "fj/protocol/bus_layout.hpp"
#include "fj/sim/drive_protocol.hpp"
#include "fj/protocol/odrive_cansimple.hpp"
#include "fj/sim/hil/realtime_clock.hpp"
#include "fj/sim/hil/stop_signal.hpp"

namespace fj::sim::hil {

inline constexpr std::uint32_t kSyncId = 0x080;
inline constexpr std::uint32_t kReportId = 0x7F0;
inline constexpr std::uint8_t kSyncCounterModulo = 240;
inline constexpr int kDefaultLockstepTimeout_ms = 2000;

constexpr std::uint8_t sync_counter(std::uint64_t tick) {
  return static_cast<std::uint8_t>(tick % kSyncCounterModulo + 1);
}

hal::CanFrame encode_sync(std::uint64_t tick);
// The counter of a well-formed SYNC (standard id 0x080, DLC 1, counter 1..240); nullopt otherwise.
std::optional<std::uint8_t> decode_sync(const hal::CanFrame& f);

enum class ReportKind : std::uint8_t { kTickDone = 0, kReady = 1, kBye = 2 };
struct Report {
  std::uint32_t tick = 0;
  LoopState state = LoopState::kBoot;
  ReportKind kind = ReportKind::kTickDone;
};
hal::CanFrame encode_report(const Report& d);
// A well-formed REPORT (id 0x7F0, DLC 6, known state and kind); nullopt otherwise.
std::optional<Report> decode_report(const hal::CanFrame& f);

// Empty when the layout can run in lockstep; else why not. CANSimple node 0x3F's ids include
// the REPORT's 0x7F0. CANSimple node 4's 0x080 is told from the SYNC by its DLC (the SYNC's is
// 1; the drive's only command on it, Get_Version, has 8); CANopen's 0x080 is the SYNC itself,
// which the CiA 402 firmware also produces (DLC 0, after its RPDOs; the plant's lockstep SYNC
// carries a counter and reaches only the controller).
template <std::size_t N>
std::string check_lockstep_layout(const protocol::BusLayout<N>& layout,
                                  DriveProtocol drives = DriveProtocol::kCanSimple) {
  if (drives == DriveProtocol::kCia402) return {};
  for (std::size_t j = 0; j < N; ++j)
    if (protocol::odrive::node_of(kReportId) == layout.drive_node_ids[j])
      return "lockstep: drive node " + std::to_string(layout.drive_node_ids[j]) +
             " collides with the REPORT id 0x7F0; use another node id";
  return {};
}

// The CAN interfaces of a `--iface` list ("vcan0", or "vcan0,vcan1,vcan2,vcan3": one per bus of
// hardware.bus_of_joint, in bus order).
std::vector<std::string> split_interfaces(const std::string& list);
// Empty when `ifaces` names exactly one interface per bus; else why not (`bus_count`:
// FirmwarePathConfig::bus_count).
std::string check_interfaces(const std::string& scenario, std::size_t bus_count,
                             const std::vector<std::string>& ifaces);

enum class WaitResult : std::uint8_t {
  kMarker,       // the awaited frame arrived (decodes)
  kTimeout,      // nothing for timeout_ms
  kSocketError,  // the socket failed (interface down, gone)
  kStopped,      // the stop flag was raised (SIGINT/SIGTERM)
  kBadMarker,    // a frame with the marker's id that does not decode
};
const char* describe(WaitResult r);

// poll() on `fd` until readable or `deadline_ns` (CLOCK_MONOTONIC); kInterrupted: a signal
// (EINTR) or an early wake; kError: the poll failed otherwise.
enum class PollResult : std::uint8_t { kReadable, kDeadline, kInterrupted, kError };
PollResult poll_readable(int fd, std::int64_t deadline_ns);

// Reads `bus` until a frame with id `marker_id` (and DLC `marker_dlc`, when >= 0) arrives,
// handing every other frame to `sink` (in arrival order). Waits in poll() on the socket, at most
// `timeout_ms` from the call (EINTR: checks the stop flag of stop_signal.hpp and waits on).
// `marker` receives the awaited frame.
template <class Sink>
WaitResult read_until(hal::SocketCanBus& bus, std::uint32_t marker_id, int timeout_ms, hal::CanFrame& marker,
                      Sink&& sink, int marker_dlc = -1) {
  const std::int64_t deadline_ns = monotonic_ns() + std::int64_t{timeout_ms} * 1'000'000;
  hal::CanFrame f;
  for (;;) {
    for (;;) {
      const hal::IoResult r = bus.receive(f);
      if (r == hal::IoResult::kBusy) break;
      if (r == hal::IoResult::kError) return WaitResult::kSocketError;
      if (f.id == marker_id && !f.is_extended() && (marker_dlc < 0 || f.dlc == marker_dlc)) {
        marker = f;
        return WaitResult::kMarker;
      }
      sink(f);
    }
    if (stop_requested()) return WaitResult::kStopped;
    switch (poll_readable(bus.native_handle(), deadline_ns)) {
      case PollResult::kReadable: break;
      case PollResult::kInterrupted: break;  // the loop head checks the stop flag
      case PollResult::kDeadline: return WaitResult::kTimeout;
      case PollResult::kError: return WaitResult::kSocketError;
    }
  }
}

// The controller's side: hal::CanBus for FirmwareLoop whose receive() serves the frames that
// came before the current SYNC, from a fixed ring (no heap; overflow is counted and loses the
// frame, as a full receive FIFO would). send() queues the tick's frames (kOk; a full queue is
// kBusy, as a full transmit FIFO would be) and send_report() sends them and the REPORT in one
// sendmmsg(): the plant reads nothing of tick k before its REPORT, so the bus carries the same
// frames in the same order as one send() each, with one system call instead of several (each
// costs 60-200 us in the UML guest). Received frames are stamped with the tick of the SYNC
// that released them.
class LockstepCanBus final : public hal::CanBus {
 public:
  static constexpr std::size_t kCapacity = 256;

  explicit LockstepCanBus(hal::SocketCanBus& socket) : socket_(socket) {}

  /// Context: host loop, between ticks. Reads until the next SYNC. kMarker: `tick()` is the new
  /// tick (0 for the first SYNC, +1 per SYNC); a counter that does not follow on is counted in
  /// sync_counter_jumps() (the plant never skips one; a jump means frames were lost in the kernel).
  WaitResult wait_for_sync(int timeout_ms);
  std::uint64_t tick() const { return tick_; }
  std::uint64_t sync_counter_jumps() const { return counter_jumps_; }
  std::uint64_t ring_overruns() const { return overruns_; }

  /// Context: host loop, after the tick. The tick's queued frames, then REPORT(tick(), state,
  /// kind), in one sendmmsg(). kOk when the kernel took all of them; frames it refused are
  /// counted in deferred_send_failures().
  hal::IoResult send_report(LoopState state, ReportKind kind = ReportKind::kTickDone);
  std::uint64_t deferred_send_failures() const { return deferred_send_failures_; }
  /// Context: host loop, after the last tick. Sends the queued frames without a REPORT (before
  /// the parting frames, which must follow the last tick's commands).
  hal::IoResult flush();

  hal::IoResult send(const hal::CanFrame& frame) override;
  hal::IoResult receive(hal::CanFrame& frame) override;
  hal::BusState bus_state() const override { return socket_.bus_state(); }
  std::uint16_t tx_error_count() const override { return socket_.tx_error_count(); }
  std::uint16_t rx_error_count() const override { return socket_.rx_error_count(); }
  std::uint32_t rx_overrun_count() const override {
    return socket_.rx_overrun_count() + static_cast<std::uint32_t>(overruns_);
  }
  hal::IoResult request_bus_off_recovery() override { return socket_.request_bus_off_recovery(); }

 private:
  hal::SocketCanBus& socket_;
  std::array<hal::CanFrame, kCapacity> ring_{};
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t tick_ = 0;
  bool synced_ = false;
  std::uint64_t counter_jumps_ = 0;
  std::uint64_t overruns_ = 0;
  std::array<hal::CanFrame, hal::SocketCanBus::kBatchFrames> out_{};  // last slot: the REPORT
  std::size_t out_count_ = 0;
  std::uint64_t deferred_send_failures_ = 0;
};

}  // namespace fj::sim::hil
