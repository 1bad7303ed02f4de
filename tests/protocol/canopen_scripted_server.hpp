#pragma once
// A scripted CiA 301 SDO server and NMT slave for the master-side tests: an object dictionary
// of (index, sub) -> bytes with read-only / read-write access, expedited answers for objects of
// up to 4 bytes (segmented if force_segmented), segmented transfers with toggle checking, and
// hooks to misbehave (silence, a wrong toggle, a wrong multiplexer). Test code: uses the heap.
#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "fj/hal/can_frame.hpp"
#include "fj/protocol/canopen_abort_codes.hpp"
#include "fj/protocol/canopen_sdo.hpp"

namespace fj::protocol::canopen::testing {

class ScriptedSdoServer {
 public:
  struct Object {
    std::vector<std::uint8_t> bytes;
    bool writable = true;
  };

  explicit ScriptedSdoServer(std::uint8_t node) : node_(node) {}

  void set(std::uint16_t index, std::uint8_t sub, std::vector<std::uint8_t> bytes, bool writable = true) {
    od_[{index, sub}] = {std::move(bytes), writable};
  }
  void set_u32(std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::size_t size, bool writable = true) {
    std::vector<std::uint8_t> b(size);
    for (std::size_t i = 0; i < size; ++i) b[i] = static_cast<std::uint8_t>(v >> (8 * i));
    set(index, sub, std::move(b), writable);
  }
  std::optional<std::uint32_t> get_u32(std::uint16_t index, std::uint8_t sub) const {
    const auto it = od_.find({index, sub});
    if (it == od_.end()) return std::nullopt;
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < it->second.bytes.size() && i < 4; ++i)
      v |= static_cast<std::uint32_t>(it->second.bytes[i]) << (8 * i);
    return v;
  }
  const Object* find(std::uint16_t index, std::uint8_t sub) const {
    const auto it = od_.find({index, sub});
    return it == od_.end() ? nullptr : &it->second;
  }

  // Misbehaviour.
  bool silent = false;            // answers nothing
  bool force_segmented = false;   // uploads of <= 4 bytes go segmented too
  bool flip_toggle = false;       // segment responses carry the wrong toggle bit
  bool wrong_multiplexer = false; // initiate responses name index + 1
  int drop_responses = 0;         // this many answers are lost on the wire (the request acts)

  std::uint32_t requests = 0;  // SDO requests received
  std::vector<std::uint8_t> toggles_seen;  // toggle bit of each segment request

  // Handles one frame from the client; returns the answer, if any.
  std::optional<hal::CanFrame> handle(const hal::CanFrame& f) {
    if (f.id != cob_id_sdo_rx(node_) || f.dlc != kSdoDlc) return std::nullopt;
    ++requests;
    if (silent) return std::nullopt;
    const std::uint8_t b0 = f.data[0];
    const std::uint8_t cs = sdo_command_specifier(b0);
    if (cs == sdo_cs::kAbort) {
      state_ = State::kIdle;
      ++aborts_received;
      last_abort_code = sdo_data_u32(f);
      return std::nullopt;
    }
    const hal::CanFrame r = answer(f, b0, cs);
    if (drop_responses > 0) {
      --drop_responses;
      return std::nullopt;
    }
    return r;
  }

  std::uint32_t aborts_received = 0;
  std::uint32_t last_abort_code = 0;

 private:
  hal::CanFrame answer(const hal::CanFrame& f, std::uint8_t b0, std::uint8_t cs) {
    if (cs == sdo_cs::kInitiateDownload) return initiate_download(f, b0);
    if (cs == sdo_cs::kInitiateUpload) return initiate_upload(f);
    if (cs == sdo_cs::kDownloadSegment) return download_segment(f, b0);
    if (cs == sdo_cs::kUploadSegment) return upload_segment(b0);
    return encode_sdo_abort(node_, 0, 0, abort_code::kCommandSpecifierInvalid, false);
  }

  enum class State { kIdle, kDownloading, kUploading };

  std::uint16_t mux_index(std::uint16_t index) const {
    return static_cast<std::uint16_t>(wrong_multiplexer ? index + 1 : index);
  }
  std::uint8_t toggle_out(std::uint8_t t) const {
    return static_cast<std::uint8_t>(flip_toggle ? t ^ 1u : t);
  }
  hal::CanFrame abort(std::uint32_t code) {
    state_ = State::kIdle;
    return encode_sdo_abort(node_, index_, sub_, code, false);
  }

  hal::CanFrame initiate_download(const hal::CanFrame& f, std::uint8_t b0) {
    index_ = sdo_index(f);
    sub_ = sdo_subindex(f);
    const auto it = od_.find({index_, sub_});
    if (it == od_.end()) return abort(abort_code::kObjectDoesNotExist);
    if (!it->second.writable) return abort(abort_code::kWriteReadOnly);
    const bool e = (b0 & 0x2u) != 0;
    const bool s = (b0 & 0x1u) != 0;
    if (e) {
      const std::size_t n = s ? 4u - ((b0 >> 2) & 0x3u) : 4u;
      if (n != it->second.bytes.size())
        return abort(n > it->second.bytes.size() ? abort_code::kLengthTooHigh : abort_code::kLengthTooLow);
      for (std::size_t i = 0; i < n; ++i) it->second.bytes[i] = f.data[4 + i];
      state_ = State::kIdle;
      return encode_sdo_download_response(node_, mux_index(index_), sub_);
    }
    expected_ = s ? sdo_data_u32(f) : 0;
    buffer_.clear();
    toggle_ = 0;
    state_ = State::kDownloading;
    return encode_sdo_download_response(node_, mux_index(index_), sub_);
  }

  hal::CanFrame download_segment(const hal::CanFrame& f, std::uint8_t b0) {
    if (state_ != State::kDownloading) return abort(abort_code::kCommandSpecifierInvalid);
    toggles_seen.push_back(sdo_toggle(b0));
    if (sdo_toggle(b0) != toggle_) return abort(abort_code::kToggleBitNotAlternated);
    const std::size_t n = 7u - ((b0 >> 1) & 0x7u);
    for (std::size_t i = 0; i < n; ++i) buffer_.push_back(f.data[1 + i]);
    const std::uint8_t t = toggle_;
    toggle_ ^= 1u;
    if ((b0 & 0x1u) != 0) {
      state_ = State::kIdle;
      if (expected_ != 0 && buffer_.size() != expected_) return abort(abort_code::kLengthMismatch);
      od_[{index_, sub_}].bytes = buffer_;
    }
    return encode_sdo_download_segment_response(node_, toggle_out(t));
  }

  hal::CanFrame initiate_upload(const hal::CanFrame& f) {
    index_ = sdo_index(f);
    sub_ = sdo_subindex(f);
    const auto it = od_.find({index_, sub_});
    if (it == od_.end()) return abort(abort_code::kObjectDoesNotExist);
    const std::vector<std::uint8_t>& b = it->second.bytes;
    if (b.size() <= 4 && !force_segmented) {
      state_ = State::kIdle;
      return encode_sdo_upload_expedited_response(node_, mux_index(index_), sub_, b.data(), b.size());
    }
    buffer_ = b;
    sent_ = 0;
    toggle_ = 0;
    state_ = State::kUploading;
    return encode_sdo_upload_initiate_response(node_, mux_index(index_), sub_,
                                               static_cast<std::uint32_t>(b.size()));
  }

  hal::CanFrame upload_segment(std::uint8_t b0) {
    if (state_ != State::kUploading) return abort(abort_code::kCommandSpecifierInvalid);
    toggles_seen.push_back(sdo_toggle(b0));
    if (sdo_toggle(b0) != toggle_) return abort(abort_code::kToggleBitNotAlternated);
    const std::size_t left = buffer_.size() - sent_;
    const std::size_t n = left < 7 ? left : 7;
    const bool last = n == left;
    const hal::CanFrame r =
        encode_sdo_upload_segment_response(node_, toggle_out(toggle_), buffer_.data() + sent_, n, last);
    sent_ += n;
    toggle_ ^= 1u;
    if (last) state_ = State::kIdle;
    return r;
  }

  std::uint8_t node_;
  std::map<std::pair<std::uint16_t, std::uint8_t>, Object> od_;
  State state_ = State::kIdle;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  std::uint32_t expected_ = 0;
  std::vector<std::uint8_t> buffer_;
  std::size_t sent_ = 0;
  std::uint8_t toggle_ = 0;
};

}  // namespace fj::protocol::canopen::testing
