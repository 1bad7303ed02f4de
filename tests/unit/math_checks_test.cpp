// all_finite (fj/math/checks.hpp), branch-free: true exactly when no coefficient is NaN or +-inf,
// wherever the bad coefficient sits, for float and double, and with signed zeros and the
// extremes of the finite range (whose products with zero stay zero).
#include <gtest/gtest.h>

#include <limits>

#include "fj/math/checks.hpp"
#include "fj/math/types.hpp"

namespace fj {
namespace {

template <class T>
void check_all_finite_on() {
  using L = std::numeric_limits<T>;
  Mat<T, 3, 4> m;
  m << T(1), T(-0.0), L::max(), -L::max(),  //
      L::min(), L::denorm_min(), T(0), T(-7),  //
      T(3), T(1e-30), T(-1e30), L::lowest();
  EXPECT_TRUE(all_finite(m));
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    for (const T bad : {L::quiet_NaN(), L::infinity(), -L::infinity()}) {
      Mat<T, 3, 4> b = m;
      b.data()[i] = bad;
      EXPECT_FALSE(all_finite(b)) << "coefficient " << i << " = " << bad;
    }
  }
  // +inf and -inf together: their products with zero are NaN too, never a cancelling sum.
  Vec<T, 2> pair(L::infinity(), -L::infinity());
  EXPECT_FALSE(all_finite(pair));
}

TEST(AllFinite, FloatIsExactlyTheAbsenceOfNanAndInf) { check_all_finite_on<float>(); }
TEST(AllFinite, DoubleIsExactlyTheAbsenceOfNanAndInf) { check_all_finite_on<double>(); }

}  // namespace
}  // namespace fj
