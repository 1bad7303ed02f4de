#pragma once
// Counts frames lost between consecutive sequence numbers of one sender (the link encoders'
// u8 counter). A gap of k means k frames never arrived. 256 or more consecutive losses alias to
// a smaller gap; at 1 kHz that is >= 256 ms without feedback, which the staleness check
// (Fault::kFeedbackStale, a few ticks) reports long before.
#include <cstdint>

namespace fj::protocol {

class SequenceTracker {
 public:
  // Feeds the sequence number of an accepted frame; returns the frames lost just before it
  // (0 for the first frame and for consecutive ones). A repeated number counts as a duplicate
  // and returns 0.
  constexpr std::uint8_t update(std::uint8_t sequence) {
    if (!has_last_) {
      has_last_ = true;
      last_ = sequence;
      return 0;
    }
    const auto step = static_cast<std::uint8_t>(sequence - last_);  // modulo 256
    last_ = sequence;
    if (step == 0) {
      duplicates_ = saturating_inc(duplicates_, 1);
      return 0;
    }
    const auto lost = static_cast<std::uint8_t>(step - 1);
    frames_lost_ = saturating_inc(frames_lost_, lost);
    return lost;
  }

  // Forget the last number (after a node restarts or a bus-off recovery): the next frame does
  // not count as a gap.
  constexpr void resynchronise() { has_last_ = false; }

  constexpr std::uint32_t frames_lost() const { return frames_lost_; }
  constexpr std::uint32_t duplicates() const { return duplicates_; }

 private:
  static constexpr std::uint32_t saturating_inc(std::uint32_t v, std::uint32_t by) {
    return v > UINT32_MAX - by ? UINT32_MAX : v + by;
  }

  std::uint32_t frames_lost_ = 0;
  std::uint32_t duplicates_ = 0;
  std::uint8_t last_ = 0;
  bool has_last_ = false;
};

}  // namespace fj::protocol
