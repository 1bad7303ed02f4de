#pragma once
// A CiA 301 SDO client for one server node: expedited and segmented download and upload, one
// transfer at a time, driven by the loop's ticks. No heap, no exceptions, bounded work per call
// (one frame in, at most one frame out). Time is the caller's Tick: a transfer whose server has
// not answered a request within timeout_ticks is aborted (abort frame 0x05040000 to the
// server) and ends kTimeout.
//
// Use: start_download()/start_upload() (or the *_value forms for 1/2/4-byte objects), then each
// tick on_response() for every frame from 0x580 + node, poll(now), and send take_request() if
// it has a frame. status() leaves kBusy exactly once per transfer:
//   kDone         the server confirmed every segment (upload: bytes_transferred() bytes in
//                 the buffer; value() for the *_value form);
//   kServerAbort  the server aborted; abort_code() is its code;
//   kClientAbort  the server's answer broke the protocol (wrong command specifier or
//                 multiplexer, toggle bit not alternated, more data than the buffer, a size
//                 that does not match): this client sent an abort with abort_code();
//   kTimeout      no answer within timeout_ticks: abort 0x05040000 sent.
// Frames that arrive while idle, or do not have the SDO shape (DLC 8, classic data frame), are
// ignored and counted (ignored_frames()).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "fj/hal/can_frame.hpp"
#include "fj/hal/tick.hpp"
#include "fj/protocol/canopen_abort_codes.hpp"
#include "fj/protocol/canopen_sdo.hpp"

namespace fj::protocol::canopen {

enum class SdoStatus : std::uint8_t { kIdle, kBusy, kDone, kServerAbort, kClientAbort, kTimeout };

constexpr const char* describe(SdoStatus s) {
  switch (s) {
    case SdoStatus::kIdle: return "idle";
    case SdoStatus::kBusy: return "busy";
    case SdoStatus::kDone: return "done";
    case SdoStatus::kServerAbort: return "aborted by the server";
    case SdoStatus::kClientAbort: return "aborted by the client";
    case SdoStatus::kTimeout: return "timeout";
  }
  return "unknown";
}

class SdoClient {
 public:
  static constexpr Tick kDefaultTimeoutTicks = 100;

  constexpr SdoClient() = default;
  constexpr SdoClient(std::uint8_t node, Tick timeout_ticks) : node_(node), timeout_ticks_(timeout_ticks) {}

  // Downloads data[0, n) to index:sub, expedited when n <= 4, else segmented. `data` must stay
  // valid until the transfer ends. False (nothing started) when busy or n == 0.
  constexpr bool start_download(std::uint16_t index, std::uint8_t sub, const std::uint8_t* data,
                                std::size_t n, Tick now) {
    if (status_ == SdoStatus::kBusy || n == 0 || data == nullptr) return false;
    begin(index, sub, now);
    upload_ = false;
    tx_data_ = data;
    size_ = n;
    if (n <= kSdoExpeditedMax) {
      expedited_ = true;
      request_ = encode_sdo_download_expedited(node_, index, sub, data, n);
    } else {
      request_ = encode_sdo_download_initiate(node_, index, sub, static_cast<std::uint32_t>(n));
    }
    has_request_ = true;
    return true;
  }
  // A 1, 2 or 4-byte value, little-endian (kept inside the client).
  constexpr bool start_download_value(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                      std::uint8_t size_bytes, Tick now) {
    if (size_bytes == 0 || size_bytes > 4 || status_ == SdoStatus::kBusy) return false;
    for (std::size_t i = 0; i < 4; ++i) value_buf_[i] = static_cast<std::uint8_t>(value >> (8 * i));
    if (!start_download(index, sub, value_buf_.data(), size_bytes, now)) return false;
    tx_data_ = nullptr;  // the internal buffer: the client stays copyable mid-transfer
    return true;
  }

  // Uploads index:sub into buf[0, capacity): the transfer is aborted (kClientAbort, 0x05040005
  // out of memory) if the server has more. `buf` must stay valid until the transfer ends.
  constexpr bool start_upload(std::uint16_t index, std::uint8_t sub, std::uint8_t* buf,
                              std::size_t capacity, Tick now) {
    if (status_ == SdoStatus::kBusy || buf == nullptr || capacity == 0) return false;
    begin(index, sub, now);
    upload_ = true;
    rx_buf_ = buf;
    capacity_ = capacity;
    request_ = encode_sdo_upload_initiate(node_, index, sub);
    has_request_ = true;
    return true;
  }
  // Up to 4 bytes into the client; value() reads them (little-endian, zero-extended).
  constexpr bool start_upload_value(std::uint16_t index, std::uint8_t sub, Tick now) {
    if (status_ == SdoStatus::kBusy) return false;
    value_buf_ = {};
    if (!start_upload(index, sub, value_buf_.data(), value_buf_.size(), now)) return false;
    rx_buf_ = nullptr;  // the internal buffer
    return true;
  }

  // A frame from the server (the caller routes 0x580 + node here). True if it was consumed by
  // the transfer in progress.
  constexpr bool on_response(const hal::CanFrame& f, Tick now) {
    if (f.id != cob_id_sdo_tx(node_) || !is_sdo_frame_shape(f) || status_ != SdoStatus::kBusy ||
        has_request_) {
      // A response while a request is still unsent cannot answer it.
      ++ignored_;
      return false;
    }
    last_activity_ = now;
    ++frames_received_;
    const std::uint8_t b0 = f.data[0];
    const std::uint8_t cs = sdo_command_specifier(b0);
    if (cs == sdo_cs::kAbort) {
      abort_code_ = sdo_data_u32(f);
      status_ = SdoStatus::kServerAbort;
      return true;
    }
    if (upload_) on_upload_response(f, cs, b0);
    else on_download_response(f, cs, b0);
    return true;
  }

  // The timeout check: call once per tick (before take_request()).
  constexpr void poll(Tick now) {
    if (status_ != SdoStatus::kBusy || has_request_) return;
    if (ticks_since(now, last_activity_) >= timeout_ticks_) {
      abort(abort_code::kSdoProtocolTimedOut, SdoStatus::kTimeout);
    }
  }

  // The frame to send now, at most one per transfer step. `now` starts the wait for its answer.
  constexpr std::optional<hal::CanFrame> take_request(Tick now) {
    if (!has_request_) return std::nullopt;
    has_request_ = false;
    last_activity_ = now;
    ++frames_sent_;
    return request_;
  }

  // Abandons a transfer in progress, sending an abort with `code` (0x08000000 general error by
  // default). Nothing happens when idle.
  constexpr void cancel(std::uint32_t code = abort_code::kGeneralError) {
    if (status_ == SdoStatus::kBusy) abort(code, SdoStatus::kClientAbort);
  }
  // Forgets a transfer in progress without telling the server (its node rebooted: it has no
  // transfer any more) and any unsent request: kIdle.
  constexpr void drop() {
    status_ = SdoStatus::kIdle;
    has_request_ = false;
  }
  // Back to kIdle (the result is forgotten; a pending abort frame is still sent).
  constexpr void reset() {
    if (status_ != SdoStatus::kBusy) status_ = SdoStatus::kIdle;
  }

  constexpr SdoStatus status() const { return status_; }
  constexpr bool busy() const { return status_ == SdoStatus::kBusy; }
  constexpr std::uint32_t abort_code() const { return abort_code_; }
  constexpr std::uint16_t index() const { return index_; }
  constexpr std::uint8_t subindex() const { return sub_; }
  constexpr std::size_t bytes_transferred() const { return done_; }
  constexpr std::uint32_t value() const {
    return static_cast<std::uint32_t>(value_buf_[0]) | static_cast<std::uint32_t>(value_buf_[1]) << 8 |
           static_cast<std::uint32_t>(value_buf_[2]) << 16 | static_cast<std::uint32_t>(value_buf_[3]) << 24;
  }
  constexpr std::uint8_t node() const { return node_; }
  constexpr Tick timeout_ticks() const { return timeout_ticks_; }
  constexpr std::uint32_t ignored_frames() const { return ignored_; }
  // SDO frames sent to / consumed from the server since construction (bus-load accounting).
  constexpr std::uint32_t frames_sent() const { return frames_sent_; }
  constexpr std::uint32_t frames_received() const { return frames_received_; }

 private:
  constexpr void begin(std::uint16_t index, std::uint8_t sub, Tick now) {
    status_ = SdoStatus::kBusy;
    index_ = index;
    sub_ = sub;
    abort_code_ = 0;
    done_ = 0;
    size_ = 0;
    toggle_ = 0;
    expedited_ = false;
    size_known_ = false;
    awaiting_segment_ = false;
    pending_segment_ = 0;
    last_activity_ = now;
  }

  constexpr void abort(std::uint32_t code, SdoStatus why) {
    abort_code_ = code;
    status_ = why;
    request_ = encode_sdo_abort(node_, index_, sub_, code, true);
    has_request_ = true;
  }

  // nullptr: the internal value buffer (kept as an offset-free choice so copies stay valid).
  constexpr const std::uint8_t* tx_ptr() const { return tx_data_ != nullptr ? tx_data_ : value_buf_.data(); }
  constexpr std::uint8_t* rx_ptr() { return rx_buf_ != nullptr ? rx_buf_ : value_buf_.data(); }

  constexpr bool multiplexer_matches(const hal::CanFrame& f) const {
    return sdo_index(f) == index_ && sdo_subindex(f) == sub_;
  }

  constexpr void on_download_response(const hal::CanFrame& f, std::uint8_t cs, std::uint8_t b0) {
    if (done_ == 0 && !awaiting_segment_) {
      // Answer to the initiate request.
      if (cs != sdo_cs::kInitiateDownloadResponse || !multiplexer_matches(f))
        return abort(abort_code::kCommandSpecifierInvalid, SdoStatus::kClientAbort);
      if (expedited_) {
        done_ = size_;
        status_ = SdoStatus::kDone;
        return;
      }
      send_download_segment();
      return;
    }
    if (cs != sdo_cs::kDownloadSegmentResponse)
      return abort(abort_code::kCommandSpecifierInvalid, SdoStatus::kClientAbort);
    if (sdo_toggle(b0) != toggle_)
      return abort(abort_code::kToggleBitNotAlternated, SdoStatus::kClientAbort);
    done_ += pending_segment_;
    toggle_ ^= 1u;
    if (done_ >= size_) {
      awaiting_segment_ = false;
      status_ = SdoStatus::kDone;
      return;
    }
    send_download_segment();
  }

  constexpr void send_download_segment() {
    const std::size_t left = size_ - done_;
    const std::size_t n = left < kSdoSegmentMax ? left : kSdoSegmentMax;
    request_ = encode_sdo_download_segment(node_, toggle_, tx_ptr() + done_, n, n == left);
    pending_segment_ = n;
    awaiting_segment_ = true;
    has_request_ = true;
  }

  constexpr void on_upload_response(const hal::CanFrame& f, std::uint8_t cs, std::uint8_t b0) {
    if (!awaiting_segment_) {
      if (cs != sdo_cs::kInitiateUpload || !multiplexer_matches(f))
        return abort(abort_code::kCommandSpecifierInvalid, SdoStatus::kClientAbort);
      const bool e = (b0 & 0x2u) != 0;
      const bool s = (b0 & 0x1u) != 0;
      if (e) {
        const std::size_t n = s ? kSdoExpeditedMax - ((b0 >> 2) & 0x3u) : kSdoExpeditedMax;
        if (n > capacity_) return abort(abort_code::kOutOfMemory, SdoStatus::kClientAbort);
        for (std::size_t i = 0; i < n; ++i) rx_ptr()[i] = f.data[4 + i];
        done_ = n;
        status_ = SdoStatus::kDone;
        return;
      }
      if (s) {
        const std::uint32_t size = sdo_data_u32(f);
        if (size > capacity_) return abort(abort_code::kOutOfMemory, SdoStatus::kClientAbort);
        size_ = size;
        size_known_ = true;
      }
      awaiting_segment_ = true;
      request_ = encode_sdo_upload_segment(node_, toggle_);
      has_request_ = true;
        return;
    }
    if (cs != sdo_cs::kUploadSegmentResponse)
      return abort(abort_code::kCommandSpecifierInvalid, SdoStatus::kClientAbort);
    if (sdo_toggle(b0) != toggle_)
      return abort(abort_code::kToggleBitNotAlternated, SdoStatus::kClientAbort);
    const std::size_t n = kSdoSegmentMax - ((b0 >> 1) & 0x7u);
    const bool last = (b0 & 0x1u) != 0;
    if (done_ + n > capacity_ || (size_known_ && done_ + n > size_))
      return abort(size_known_ && done_ + n > size_ ? abort_code::kLengthTooHigh : abort_code::kOutOfMemory,
                   SdoStatus::kClientAbort);
    for (std::size_t i = 0; i < n; ++i) rx_ptr()[done_ + i] = f.data[1 + i];
    done_ += n;
    toggle_ ^= 1u;
    if (last) {
      awaiting_segment_ = false;
      if (size_known_ && done_ != size_)
        return abort(abort_code::kLengthTooLow, SdoStatus::kClientAbort);
      status_ = SdoStatus::kDone;
      return;
    }
    request_ = encode_sdo_upload_segment(node_, toggle_);
    has_request_ = true;
  }

  std::uint8_t node_ = 1;
  Tick timeout_ticks_ = kDefaultTimeoutTicks;
  SdoStatus status_ = SdoStatus::kIdle;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  std::uint32_t abort_code_ = 0;
  bool upload_ = false;
  bool expedited_ = false;
  bool size_known_ = false;
  bool awaiting_segment_ = false;
  std::uint8_t toggle_ = 0;
  const std::uint8_t* tx_data_ = nullptr;
  std::uint8_t* rx_buf_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t size_ = 0;
  std::size_t done_ = 0;
  std::size_t pending_segment_ = 0;
  std::array<std::uint8_t, 4> value_buf_{};
  hal::CanFrame request_{};
  bool has_request_ = false;
  Tick last_activity_ = 0;
  std::uint32_t ignored_ = 0;
  std::uint32_t frames_sent_ = 0;
  std::uint32_t frames_received_ = 0;
};

}  // namespace fj::protocol::canopen
