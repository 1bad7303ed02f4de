#pragma once
// Per-tick timing samples (period error, execution time) kept in a buffer allocated and
// written (so resident) before the loop starts: add() never allocates or touches a new page,
// so the process's resident memory does not grow with the run; samples beyond the capacity are
// counted, not stored. 8 bytes a tick (4.8 MB for 10 min at 1 kHz).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace fj::sim::hil {

class SampleStats {
 public:
  explicit SampleStats(std::size_t capacity) : samples_ns_(capacity, 0) {}

  /// Context: loop. No allocation.
  void add(std::int64_t ns) {
    if (n_ < samples_ns_.size()) samples_ns_[n_++] = ns;
    else ++not_stored_;
  }

  std::size_t count() const { return n_; }

  /// {"p50_us", "p99_us", "max_us", "samples"} (sorts a copy; after the loop).
  nlohmann::json summary_us() const {
    std::vector<std::int64_t> s(samples_ns_.begin(), samples_ns_.begin() + static_cast<std::ptrdiff_t>(n_));
    std::sort(s.begin(), s.end());
    auto pct = [&](double p) {
      if (s.empty()) return 0.0;
      const auto i = static_cast<std::size_t>(p * static_cast<double>(s.size() - 1) + 0.5);
      return static_cast<double>(s[i]) * 1e-3;
    };
    return {{"p50_us", pct(0.5)}, {"p99_us", pct(0.99)}, {"max_us", s.empty() ? 0.0 : static_cast<double>(s.back()) * 1e-3},
            {"samples", s.size()}, {"not_stored", not_stored_}};
  }

 private:
  std::vector<std::int64_t> samples_ns_;
  std::size_t n_ = 0;
  std::uint64_t not_stored_ = 0;
};

}  // namespace fj::sim::hil
