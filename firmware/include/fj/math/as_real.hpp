#pragma once
// A 64-bit integer (a tick count, an unwrapped encoder count) as the scalar T. A value that fits
// in 32 bits is converted from 32 bits: one instruction on a core with an FPU (vcvt), where the
// 64-bit conversion is a library call (__floatdisf and __floatundisf were 84 instructions of the
// M4F adaptive tick; docs/benchmarks.md). The result is the same either way: both round the
// same integer to the nearest T.
#include <cstdint>
#include <limits>

namespace fj {

template <class T>
constexpr T as_real(std::uint64_t n) {
  return n <= std::numeric_limits<std::uint32_t>::max() ? static_cast<T>(static_cast<std::uint32_t>(n))
                                                        : static_cast<T>(n);
}

template <class T>
constexpr T as_real(std::int64_t n) {
  return n >= std::numeric_limits<std::int32_t>::min() && n <= std::numeric_limits<std::int32_t>::max()
             ? static_cast<T>(static_cast<std::int32_t>(n))
             : static_cast<T>(n);
}

}  // namespace fj
