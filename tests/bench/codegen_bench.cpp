// fj-chain-codegen's closed forms against SerialChain's recursive algorithms, side by side: M(q),
// C(q, dq) dq and g(q) on the 3-joint arm and the 7-joint iiwa (docs/robots.md). Each call at
// one of 64 seeded random states in turn, so nothing is hoisted out of the loop.
#include <benchmark/benchmark.h>

#include <array>
#include <random>

#include "fj/robots/lbr_iiwa14.hpp"
#include "fj/robots/lbr_iiwa14_closed_form.hpp"
#include "fj/robots/three_joint_arm.hpp"
#include "fj/robots/three_joint_arm_closed_form.hpp"

namespace fj::bench {
namespace {

template <int N>
struct States {
  std::array<Vec<double, N>, 64> q, dq;
  States() {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (std::size_t k = 0; k < q.size(); ++k)
      for (int i = 0; i < N; ++i) {
        q[k](i) = u(rng);
        dq[k](i) = u(rng);
      }
  }
};

template <int N>
SerialChain<double, N> chain() {
  if constexpr (N == 3) {
    return robots::three_joint_arm<double>();
  } else {
    return robots::lbr_iiwa14<double>();
  }
}
template <int N>
using ClosedForm = std::conditional_t<N == 3, robots::three_joint_arm_closed_form, robots::lbr_iiwa14_closed_form>;

// What: 0 = M, 1 = C dq, 2 = g. Generated: the closed form, else SerialChain.
template <int N, int What, bool Generated>
void BM_ChainDynamics(benchmark::State& state) {
  const SerialChain<double, N> c = chain<N>();
  const States<N> s;
  std::size_t k = 0;
  for (auto _ : state) {
    const Vec<double, N>& q = s.q[k];
    const Vec<double, N>& dq = s.dq[k];
    k = (k + 1) & 63u;
    if constexpr (What == 0) {
      SquareMat<double, N> m = Generated ? ClosedForm<N>::template inertia<double>(q) : c.inertia(q);
      benchmark::DoNotOptimize(m);
    } else if constexpr (What == 1) {
      Vec<double, N> v = Generated ? ClosedForm<N>::template coriolis_dq<double>(q, dq)
                                   : c.template dynamics<double>(q, dq, dq, Vec<double, N>::Zero(), false);
      benchmark::DoNotOptimize(v);
    } else {
      Vec<double, N> v = Generated ? ClosedForm<N>::template gravity<double>(q) : c.gravity(q);
      benchmark::DoNotOptimize(v);
    }
  }
}

BENCHMARK(BM_ChainDynamics<3, 0, false>)->Name("BM_ChainInertia/three_joint/serial_chain");
BENCHMARK(BM_ChainDynamics<3, 0, true>)->Name("BM_ChainInertia/three_joint/closed_form");
BENCHMARK(BM_ChainDynamics<3, 1, false>)->Name("BM_ChainCoriolisDq/three_joint/serial_chain");
BENCHMARK(BM_ChainDynamics<3, 1, true>)->Name("BM_ChainCoriolisDq/three_joint/closed_form");
BENCHMARK(BM_ChainDynamics<3, 2, false>)->Name("BM_ChainGravity/three_joint/serial_chain");
BENCHMARK(BM_ChainDynamics<3, 2, true>)->Name("BM_ChainGravity/three_joint/closed_form");
BENCHMARK(BM_ChainDynamics<7, 0, false>)->Name("BM_ChainInertia/iiwa14/serial_chain");
BENCHMARK(BM_ChainDynamics<7, 0, true>)->Name("BM_ChainInertia/iiwa14/closed_form");
BENCHMARK(BM_ChainDynamics<7, 1, false>)->Name("BM_ChainCoriolisDq/iiwa14/serial_chain");
BENCHMARK(BM_ChainDynamics<7, 1, true>)->Name("BM_ChainCoriolisDq/iiwa14/closed_form");
BENCHMARK(BM_ChainDynamics<7, 2, false>)->Name("BM_ChainGravity/iiwa14/serial_chain");
BENCHMARK(BM_ChainDynamics<7, 2, true>)->Name("BM_ChainGravity/iiwa14/closed_form");

}  // namespace
}  // namespace fj::bench
