#pragma once
// Per-tick timing samples (period error, execution time) kept in a buffer reserved before the
// loop starts: add() never allocates; samples beyond the capacity are counted, not stored.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace fj::sim::hil {

class SampleStats {
 public:
  explicit SampleStats(std::size_t capacity) { samples_ns_.reserve(capacity); }

  /// Context: loop. No allocation.
  void add(std::int64_t ns) {
    if (samples_ns_.size() < samples_ns_.capacity()) samples_ns_.push_back(ns);
    else ++not_stored_;
  }

  std::size_t count() const { return samples_ns_.size(); }

  /// {"p50_us", "p99_us", "max_us", "samples"} (sorts a copy; after the loop).
  nlohmann::json summary_us() const {
    std::vector<std::int64_t> s = samples_ns_;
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
  std::uint64_t not_stored_ = 0;
};

}  // namespace fj::sim::hil
