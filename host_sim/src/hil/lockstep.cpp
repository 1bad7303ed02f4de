#include "fj/sim/hil/lockstep.hpp"

#include <poll.h>

#include <cerrno>

#include "fj/protocol/byte_order.hpp"

namespace fj::sim::hil {

std::vector<std::string> split_interfaces(const std::string& list) {
  std::vector<std::string> out;
  std::size_t from = 0;
  for (;;) {
    const std::size_t comma = list.find(',', from);
    out.push_back(list.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return out;
}

std::string check_interfaces(const std::string& scenario, std::size_t bus_count,
                             const std::vector<std::string>& ifaces) {
  for (const auto& i : ifaces)
    if (i.empty()) return "--iface: an empty interface name in the list";
  if (ifaces.size() == bus_count) return {};
  std::string example;
  for (std::size_t b = 0; b < bus_count; ++b) example += (b ? ",vcan" : "vcan") + std::to_string(b);
  return scenario + ": hardware.bus_of_joint puts the joints on " + std::to_string(bus_count) +
         (bus_count == 1 ? " bus" : " buses") + ", but --iface names " + std::to_string(ifaces.size()) +
         " interface(s): give one per bus, in bus order (e.g. --iface " + example + ")";
}

hal::CanFrame encode_sync(std::uint64_t tick) {
  hal::CanFrame f;
  f.id = kSyncId;
  f.dlc = 1;
  f.data[0] = sync_counter(tick);
  return f;
}

std::optional<std::uint8_t> decode_sync(const hal::CanFrame& f) {
  if (f.id != kSyncId || f.flags != 0 || f.dlc != 1) return std::nullopt;
  if (f.data[0] < 1 || f.data[0] > kSyncCounterModulo) return std::nullopt;
  return f.data[0];
}

hal::CanFrame encode_report(const Report& d) {
  hal::CanFrame f;
  f.id = kReportId;
  f.dlc = 6;
  protocol::put_u32_le<0>(f.data, d.tick);
  f.data[4] = static_cast<std::uint8_t>(d.state);
  f.data[5] = static_cast<std::uint8_t>(d.kind);
  return f;
}

std::optional<Report> decode_report(const hal::CanFrame& f) {
  if (f.id != kReportId || f.flags != 0 || f.dlc != 6) return std::nullopt;
  if (f.data[4] > static_cast<std::uint8_t>(LoopState::kFault)) return std::nullopt;
  if (f.data[5] > static_cast<std::uint8_t>(ReportKind::kBye)) return std::nullopt;
  return Report{protocol::get_u32_le<0>(f.data), static_cast<LoopState>(f.data[4]),
                static_cast<ReportKind>(f.data[5])};
}

const char* describe(WaitResult r) {
  switch (r) {
    case WaitResult::kMarker: return "ok";
    case WaitResult::kTimeout: return "timed out";
    case WaitResult::kSocketError: return "socket error";
    case WaitResult::kStopped: return "stopped by a signal";
    case WaitResult::kBadMarker: return "malformed lockstep frame";
  }
  return "?";
}

PollResult poll_readable(int fd, std::int64_t deadline_ns) {
  const std::int64_t left_ns = deadline_ns - monotonic_ns();
  if (left_ns <= 0) return PollResult::kDeadline;
  pollfd p{fd, POLLIN, 0};
  const int ms = static_cast<int>((left_ns + 999'999) / 1'000'000);
  const int n = ::poll(&p, 1, ms);
  if (n > 0) return (p.revents & (POLLERR | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0 ? PollResult::kError
                                                                                          : PollResult::kReadable;
  if (n == 0) return monotonic_ns() >= deadline_ns ? PollResult::kDeadline : PollResult::kInterrupted;
  return errno == EINTR ? PollResult::kInterrupted : PollResult::kError;
}


WaitResult LockstepCanBus::wait_for_sync(int timeout_ms) {
  hal::CanFrame sync;
  const WaitResult r = read_until(socket_, kSyncId, timeout_ms, sync, [this](const hal::CanFrame& f) {
    if (count_ == kCapacity) {
      ++overruns_;
      return;
    }
    ring_[(head_ + count_) % kCapacity] = f;
    ++count_;
  }, /*marker_dlc=*/1);  // a DLC-1 frame on 0x080: CANSimple node 4's Get_Version (DLC 8) is the loop's
  if (r != WaitResult::kMarker) return r;
  const auto counter = decode_sync(sync);
  if (!counter) return WaitResult::kBadMarker;
  if (synced_) ++tick_;
  if (*counter != sync_counter(tick_)) ++counter_jumps_;
  synced_ = true;
  return r;
}

hal::IoResult LockstepCanBus::send(const hal::CanFrame& frame) {
  if (!hal::is_well_formed(frame) || frame.is_error()) return socket_.send(frame);  // refused as the socket refuses it
  if (out_count_ + 1 >= out_.size()) return hal::IoResult::kBusy;  // the REPORT keeps its slot
  out_[out_count_++] = frame;
  return hal::IoResult::kOk;
}

hal::IoResult LockstepCanBus::send_report(LoopState state, ReportKind kind) {
  out_[out_count_++] = encode_report({static_cast<std::uint32_t>(tick_), state, kind});
  return flush();
}

hal::IoResult LockstepCanBus::flush() {
  const std::size_t n = out_count_;
  out_count_ = 0;
  const std::size_t sent = socket_.send_batch(std::span<const hal::CanFrame>(out_.data(), n));
  if (sent == n) return hal::IoResult::kOk;
  deferred_send_failures_ += n - sent;
  return hal::IoResult::kError;
}

hal::IoResult LockstepCanBus::receive(hal::CanFrame& frame) {
  if (count_ == 0) return hal::IoResult::kBusy;
  frame = ring_[head_];
  frame.timestamp_ticks = tick_;
  head_ = (head_ + 1) % kCapacity;
  --count_;
  return hal::IoResult::kOk;
}

}  // namespace fj::sim::hil
