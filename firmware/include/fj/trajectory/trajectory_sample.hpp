#pragma once
// A desired link trajectory and its first four time derivatives at one instant. The paper's
// laws need q_md, q_md', q_md''; q_md contains q_ld'' (through W_d), so q_md'' needs q_ld''''.
#include "fj/math/types.hpp"

namespace fj {

template <class T, int N>
struct TrajectorySample {
  Vec<T, N> q_rad = Vec<T, N>::Zero();
  Vec<T, N> dq_rad_s = Vec<T, N>::Zero();
  Vec<T, N> ddq_rad_s2 = Vec<T, N>::Zero();
  Vec<T, N> d3q_rad_s3 = Vec<T, N>::Zero();
  Vec<T, N> d4q_rad_s4 = Vec<T, N>::Zero();
};

}  // namespace fj
