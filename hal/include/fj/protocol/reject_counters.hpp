#pragma once
// Per-reason counts of refused frames, plus the accepted count. Saturating: at ~6000 frames/s
// a wrapping uint32 would restart from 0 after 8 days and hide a persistent fault.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "fj/protocol/reject_reason.hpp"

namespace fj::protocol {

struct RejectCounters {
  std::array<std::uint32_t, kRejectReasonCount> rejected{};  // indexed by RejectReason
  std::uint32_t accepted = 0;

  constexpr void count_accepted() { accepted = inc(accepted); }

  constexpr void count_rejected(RejectReason r) {
    const auto i = static_cast<std::size_t>(r);
    if (i < rejected.size()) rejected[i] = inc(rejected[i]);
  }

  constexpr std::uint32_t of(RejectReason r) const {
    const auto i = static_cast<std::size_t>(r);
    return i < rejected.size() ? rejected[i] : 0;
  }

  constexpr std::uint32_t total_rejected() const {
    std::uint32_t sum = 0;
    for (const std::uint32_t n : rejected) sum = n > kMax - sum ? kMax : sum + n;
    return sum;
  }

  friend constexpr bool operator==(const RejectCounters&, const RejectCounters&) = default;

 private:
  static constexpr std::uint32_t kMax = std::numeric_limits<std::uint32_t>::max();
  static constexpr std::uint32_t inc(std::uint32_t v) { return v == kMax ? v : v + 1; }
};

}  // namespace fj::protocol
