#pragma once
// Fixed-size linear-algebra aliases used throughout the core. Nothing here may allocate:
// every type is an Eigen fixed-size object whose storage is inline.
#include <Eigen/Core>

// For the few small functions on the hot path that GCC will not inline on jets by itself.
#if defined(__GNUC__)
#define FJ_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define FJ_ALWAYS_INLINE inline
#endif

namespace fj {

template <class T, int N>
using Vec = Eigen::Matrix<T, N, 1>;

template <class T, int R, int C>
using Mat = Eigen::Matrix<T, R, C>;

template <class T, int N>
using SquareMat = Eigen::Matrix<T, N, N>;

}  // namespace fj
