// SocketCanBus::send / receive: one non-blocking system call each, no heap, no exceptions.
#include <linux/can.h>
#include <sys/socket.h>
#include <time.h>

#include <cerrno>
#include <cstdint>
#include <limits>

#include "fj/hal/socketcan/frame_conversion.hpp"
#include "fj/hal/socketcan/socket_can_bus.hpp"

namespace fj::hal {
namespace {

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  ::clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// CLOCK_REALTIME minus CLOCK_MONOTONIC, now. The realtime read is bracketed by two monotonic
// reads and paired with their midpoint, so the error is at most half the bracket; a bracket
// stretched by preemption (seen: >100 us in the UML guest on a busy machine) is retried twice
// and the tightest one kept. Three vDSO reads, ~60 ns, on a normal host.
std::int64_t realtime_minus_monotonic_ns() {
  std::int64_t best_offset = 0;
  std::int64_t best_gap = std::numeric_limits<std::int64_t>::max();
  for (int attempt = 0; attempt < 3; ++attempt) {
    const std::int64_t m1 = clock_ns(CLOCK_MONOTONIC);
    const std::int64_t r = clock_ns(CLOCK_REALTIME);
    const std::int64_t m2 = clock_ns(CLOCK_MONOTONIC);
    const std::int64_t gap = m2 - m1;
    if (gap < best_gap) {
      best_gap = gap;
      best_offset = r - (m1 + gap / 2);
    }
    if (gap <= 2'000) break;
  }
  return best_offset;
}

// Room for the two ancillary messages open() asks for: SCM_TIMESTAMPNS and SO_RXQ_OVFL.
constexpr std::size_t kControlBytes =
    CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t));

}  // namespace

IoResult SocketCanBus::fail_send(int err) noexcept {
  ++stats_.send_errors;
  if (err != 0) stats_.last_errno = err;
  return IoResult::kError;
}

IoResult SocketCanBus::send(const CanFrame& frame) noexcept {
  if (fd_ < 0) return fail_send(EBADF);
  if (errors_.state == BusState::kBusOff) return fail_send(0);
  can_frame k{};
  if (!socketcan::to_linux_frame(frame, k)) return fail_send(0);
  const ssize_t n = ::send(fd_, &k, sizeof k, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof k)) {
    ++stats_.frames_sent;
    return IoResult::kOk;
  }
  const int err = n < 0 ? errno : EIO;  // a short write of a CAN frame should not happen
  if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS) {
    ++stats_.send_busy;
    stats_.last_errno = err;
    return IoResult::kBusy;
  }
  return fail_send(err);  // ENETDOWN (interface down) and everything else
}

IoResult SocketCanBus::receive(CanFrame& frame) noexcept {
  if (fd_ < 0) {
    ++stats_.receive_errors;
    return IoResult::kError;
  }
  for (int i = 0; i < kMaxErrorFramesPerReceive; ++i) {
    can_frame k{};
    iovec iov{&k, sizeof k};
    alignas(cmsghdr) unsigned char control[kControlBytes];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;

    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int err = errno;
      if (err == EAGAIN || err == EWOULDBLOCK || err == EINTR) return IoResult::kBusy;
      ++stats_.receive_errors;
      stats_.last_errno = err;
      return IoResult::kError;
    }
    if (n != static_cast<ssize_t>(CAN_MTU) || (msg.msg_flags & MSG_TRUNC) != 0) {
      ++stats_.receive_errors;  // CAN FD is not enabled on this socket: cannot happen
      stats_.last_errno = EIO;
      return IoResult::kError;
    }

    bool stamped = false;
    std::int64_t stamp_realtime_ns = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts{};
        __builtin_memcpy(&ts, CMSG_DATA(c), sizeof ts);
        stamp_realtime_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
        stamped = true;
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        __builtin_memcpy(&drops, CMSG_DATA(c), sizeof drops);
        if (drops > kernel_drops_) kernel_drops_ = drops;
      }
    }

    CanFrame f = socketcan::from_linux_frame(k);
    // The realtime-to-monotonic offset only moves with NTP slewing (<= 500 ppm) or a clock step,
    // so it is re-measured every kOffsetRefreshFrames frames, not per frame: in a UML guest each
    // clock read is a system call of 60-200 us and a per-frame bracket made a 1 kHz tick take
    // 40-84 ms (strace -c, HIL harness). 64 frames is ~10 ms of the 2-joint bus at 1 kHz.
    if (stamped && frames_since_offset_ == 0) rt_minus_mono_ns_ = realtime_minus_monotonic_ns();
    if (stamped && ++frames_since_offset_ >= kOffsetRefreshFrames) frames_since_offset_ = 0;
    const std::int64_t mono_stamp =
        stamped ? stamp_realtime_ns - rt_minus_mono_ns_ : clock_ns(CLOCK_MONOTONIC);
    f.timestamp_ticks =
        socketcan::monotonic_ns_to_ticks(mono_stamp, tick_origin_ns_, tick_period_ns_);
    if (f.is_error()) {
      socketcan::apply_error_frame(f, errors_);
      if (!pass_error_frames_) continue;
    } else {
      ++stats_.frames_received;
    }
    frame = f;
    return IoResult::kOk;
  }
  return IoResult::kBusy;  // only error frames so far; the rest waits for the next call
}

std::uint32_t SocketCanBus::rx_overrun_count() const {
  const std::uint64_t sum =
      std::uint64_t{kernel_drops_} + std::uint64_t{errors_.controller_rx_overflows};
  const std::uint64_t max = std::numeric_limits<std::uint32_t>::max();
  return static_cast<std::uint32_t>(sum < max ? sum : max);
}

}  // namespace fj::hal
