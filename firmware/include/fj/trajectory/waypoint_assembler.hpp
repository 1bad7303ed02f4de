#pragma once
// Joins the per-joint waypoint frames of a stream (fj/protocol/waypoint_frame.hpp) into
// waypoints and pushes them into a StreamedReference.
//
// Contract:
//   - A waypoint is pushed when the frames of every joint with the same index have arrived, in
//     any order. A frame of a newer index while one is pending drops the pending waypoint
//     (counted `incomplete`; the reference fills the gap by interpolation, its own contract).
//     A frame of an older index than the pending one is counted `stale` and dropped; a second
//     frame of one joint for the pending index is counted `repeated` and dropped (the first
//     one stands).
//   - Indices are rebased: the first waypoint completed is index 0 of the reference, whose time
//     is run time 0 (the loop enables its drives only once the reference has waypoints, and
//     starts its run clock when they are enabled: FirmwareLoop). A host may therefore number
//     its waypoints from any value; it must not wrap them within a run.
//   - What the reference does with a complete waypoint (accepted, duplicate, late, too early)
//     is counted by the reference (StreamedReference::counters()).
// Statically sized; no heap; no exceptions; bounded time.
#include <cstdint>

#include "fj/math/types.hpp"
#include "fj/protocol/waypoint_frame.hpp"
#include "fj/trajectory/streamed_reference.hpp"

namespace fj {

struct WaypointAssemblyCounters {
  std::uint32_t frames = 0;      // frames taken (decoded by the loop)
  std::uint32_t complete = 0;    // waypoints completed and handed to the reference
  std::uint32_t incomplete = 0;  // pending waypoints dropped because a newer index arrived
  std::uint32_t stale = 0;       // frames of an index older than the pending one
  std::uint32_t repeated = 0;    // a joint's second frame for the pending index
};

template <class T, int N, int Capacity = 32>
class WaypointAssembler {
  static_assert(N >= 1 && N <= protocol::waypoint::kMaxJoints, "16 joints per stream node");

 public:
  using Reference = StreamedReference<T, N, Capacity>;

  explicit WaypointAssembler(Reference& reference) : ref_(reference) {}

  const WaypointAssemblyCounters& counters() const { return counters_; }
  const Reference& reference() const { return ref_; }

  // One decoded frame (joint < N: the decoder checks it).
  void take(const protocol::waypoint::Waypoint& w) {
    if (w.joint >= N) return;
    ++counters_.frames;
    if (have_pending_ && w.index != pending_index_) {
      if (static_cast<std::int32_t>(w.index - pending_index_) < 0) {
        ++counters_.stale;
        return;
      }
      ++counters_.incomplete;
      have_pending_ = false;
    }
    if (!have_pending_) {
      have_pending_ = true;
      pending_index_ = w.index;
      seen_mask_ = 0;
    }
    const auto bit = static_cast<std::uint32_t>(1u << w.joint);  // joint < N <= 16 (decoder)
    if ((seen_mask_ & bit) != 0) {
      ++counters_.repeated;
      return;
    }
    seen_mask_ |= bit;
    pending_(static_cast<int>(w.joint)) = static_cast<T>(w.position_rad);
    if (seen_mask_ != kAllJoints) return;
    have_pending_ = false;
    if (!have_origin_) {
      have_origin_ = true;
      origin_ = w.index;
    }
    ++counters_.complete;
    (void)ref_.push(w.index - origin_, pending_);
  }

  // Forget the stream (a new run from a new origin).
  void reset() {
    have_pending_ = have_origin_ = false;
    seen_mask_ = 0;
    counters_ = {};
    ref_.reset();
  }

 private:
  Reference& ref_;
  Vec<T, N> pending_ = Vec<T, N>::Zero();
  static constexpr std::uint32_t kAllJoints = (1u << N) - 1u;
  std::uint32_t seen_mask_ = 0;  // bit j: joint j's frame of the pending index has arrived
  std::uint32_t pending_index_ = 0;
  std::uint32_t origin_ = 0;
  bool have_pending_ = false;
  bool have_origin_ = false;
  WaypointAssemblyCounters counters_{};
};

}  // namespace fj
