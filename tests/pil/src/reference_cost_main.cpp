// Reference-cost image: what sampling the references costs on the target at late run times.
// Under QEMU with -icount shift=0 SysTick counts 25 MHz against 1 instruction per ns, so one
// count is 40 instructions (docs/benchmarks.md). For each run time (ticks at 1 kHz: 1e3 ticks
// = 1 s up to 1e10 = 116 days) it samples the paper's sinusoid and a rest-to-rest move
// kSamples times at an exact RunTime, and the sinusoid at the same time as float seconds (what
// the loop passed before: past 4096 rad, sin_cos hands over to newlib's sinf), and prints
//   REFCOST ticks=K sinusoid_exact=C rest_to_rest_exact=C sinusoid_seconds=C
// with C the SysTick counts per kSamples samples. Exit 0.
#include <cstdint>

#include "fj/board/console.hpp"
#include "fj/board/systick.hpp"
#include "fj/trajectory/desired_trajectory.hpp"
#include "fj/trajectory/run_time.hpp"

#ifndef FJ_PIL_SCALAR
#define FJ_PIL_SCALAR float
#endif

namespace {

using T = FJ_PIL_SCALAR;
constexpr int kSamples = 100;
constexpr std::uint32_t kPeriodNs = 1000000;
volatile T g_sink = T(0);

fj::DesiredTrajectory<T, 2> rest_to_rest() {
  fj::DesiredTrajectory<T, 2> d;
  d.kind = fj::TrajectoryKind::kRestToRest;
  d.rest_to_rest.start_rad << T(0.2), T(0.3);
  d.rest_to_rest.goal_rad << T(1.2), T(1.0);
  d.rest_to_rest.start_s = T(0);
  d.rest_to_rest.duration_s = T(2);
  return d;
}

template <class F>
std::uint32_t counts_of(F&& f) {
  const std::uint32_t start = fj::board::systick_value();
  for (int i = 0; i < kSamples; ++i) f(i);
  const std::uint32_t end = fj::board::systick_value();
  return (start - end) & fj::board::kSysTickMaxReload;
}

// At namespace scope, not in main's frame: each DesiredTrajectory holds every reference kind
// (about 700 B in double on the M7, over the images' per-function stack limit for two).
const fj::DesiredTrajectory<T, 2> sinusoid = fj::paper_trajectory<T>();
const fj::DesiredTrajectory<T, 2> move = rest_to_rest();

}  // namespace

int main() {
  auto& c = fj::board::console();
  fj::board::systick_start(fj::board::kSysTickMaxReload + 1);
  for (const std::uint64_t ticks : {1000ull, 1000000ull, 100000000ull, 10000000000ull}) {
    const std::uint32_t exact = counts_of([&](int i) {
      g_sink = sinusoid.sample(fj::RunTime<T>::of_ticks(ticks + static_cast<std::uint64_t>(i), kPeriodNs)).q_rad(0);
    });
    const std::uint32_t r2r = counts_of([&](int i) {
      g_sink = move.sample(fj::RunTime<T>::of_ticks(ticks + static_cast<std::uint64_t>(i), kPeriodNs)).q_rad(0);
    });
    const T seconds = static_cast<T>(ticks) * T(1e-3);
    const std::uint32_t old = counts_of([&](int i) {
      g_sink = sinusoid.sample(fj::RunTime<T>(seconds + static_cast<T>(i) * T(1e-3))).q_rad(0);
    });
    c.text("REFCOST ticks=").u64(ticks).text(" sinusoid_exact=").u64(exact).text(" rest_to_rest_exact=").u64(r2r)
        .text(" sinusoid_seconds=").u64(old).text("\n");
  }
  fj::board::systick_stop();
  c.flush();
  return 0;
}

// systick_start enables the SysTick interrupt; its range (0.67 s) exceeds each stretch.
extern "C" void SysTick_Handler() {}
