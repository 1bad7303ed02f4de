// Tick cost of a core law on a serial arm from a URDF, on the target. The arm is the generated
// header of constants (firmware/include/fj/robots/, written by fj-chain-header): the image
// parses nothing. Selected at build time:
//   FJ_CHAIN_DOF    3 (three_joint_arm) | 7 (lbr_iiwa14); the arms, their elastic part and their
//                   move are tests/support/chain_cases.hpp's
//   FJ_CHAIN_LAW    0 adaptive (the paper's, 10 N parameters adapted) | 1 passivity_based |
//                   2 adaptive_passivity (the arm's link parameters adapted, K and J known) |
//                   3 joint_impedance with the collision monitor (the momentum observer, its
//                   contact and collision levels, the gravity reaction armed) after it, as the
//                   loop runs them with scenario `interaction`; the monitor's share of each tick
//                   is measured on its own too (`observer_cost`)
//   FJ_PIL_SCALAR   float (M4F) | double (M7)
// The law steps in the SysTick interrupt (at 50 Hz, see kCountsPerPeriod) on a measurement
// near the reference (so that every tick does a tracking tick's work); SysTick is read around
// each step. After
// FJ_CTRL_TICKS ticks the image prints one line in run_pil.py's format,
//   PIL_SUMMARY {"period_s":0.001,"scalar":"double","ticks":N,"faults":F,"tick_cost":{...}}
// and exits 0 (1 if the law rejected its configuration).
#include <atomic>
#include <cstdint>

#include "fj/board/console.hpp"
#include "fj/board/systick.hpp"
#include "chain_cases.hpp"
#include "fj/control/joint_impedance_controller.hpp"
#include "fj/interaction/interaction_monitor.hpp"
#include "tick_cost.hpp"

namespace {

using T = FJ_PIL_SCALAR;
constexpr int N = FJ_CHAIN_DOF;
using Arm = fj::SerialChain<T, N>;
constexpr double kPeriod_s = 1e-3;
constexpr std::uint32_t kTicks = FJ_CTRL_TICKS;
// SysTick runs at 50 Hz here, not at the law's 1 kHz: a tick longer than the SysTick period
// cannot be measured (the count wraps), and the 7-joint ticks take more than 1 ms of the
// emulated 1-instruction-per-ns clock. The law still integrates with its 1 ms period.
constexpr std::uint32_t kCountsPerPeriod = fj::board::systick_counts_per_period(50);

#if FJ_CHAIN_LAW == 0
using Law = fj::AdaptiveController<Arm>;
Law make_law() { return fj::test::make_chain_adaptive<T, N>(T(kPeriod_s)); }
constexpr const char* kLawName = "adaptive";
#elif FJ_CHAIN_LAW == 1
using Law = fj::PassivityBasedController<Arm>;
Law make_law() { return fj::test::make_chain_passivity<T, N>(T(kPeriod_s)); }
constexpr const char* kLawName = "passivity_based";
#elif FJ_CHAIN_LAW == 2
using Law = fj::AdaptivePassivityController<Arm>;
Law make_law() { return fj::test::make_chain_adaptive_passivity<T, N>(T(kPeriod_s)); }
constexpr const char* kLawName = "adaptive_passivity";
#else
#define FJ_CHAIN_WITH_MONITOR 1
using Law = fj::JointImpedanceController<Arm>;
// The law's default gains (K_q 100 N m/rad, D 10 N m s/rad: below every joint's stiffness).
Law make_law() {
  return Law(fj::test::elastic_arm<T, N>(), fj::test::arm_move<T, N>(), fj::JointImpedanceGains<T, N>{}, T(kPeriod_s));
}
constexpr const char* kLawName = "joint_impedance_observer";
using Monitor = fj::InteractionMonitor<Arm>;
// The observer at 200 1/s (iiwa14-collision's) and levels no tracking tick reaches, so that the
// gravity reaction stays armed and every tick is a monitoring one.
Monitor make_monitor() {
  Monitor::Options o;
  o.observer.gain_per_s.setConstant(T(200));
  o.observer.contact_threshold_Nm.setConstant(T(1e6));
  o.observer.collision_threshold_Nm.setConstant(T(2e6));
  o.observer.period_s = T(kPeriod_s);
  o.reaction = fj::CollisionReaction::kGravity;
  o.damping_Nms_per_rad.setConstant(T(1));
  return Monitor(fj::test::elastic_arm<T, N>(), o);
}
Monitor g_monitor = make_monitor();
fj::pil::TickCost g_monitor_cost;
#endif

Law g_law = make_law();
const Arm g_arm = fj::test::elastic_arm<T, N>();
fj::JointMeasurement<T, N> g_sensor{};
fj::Vec<T, N> g_command_Nm = fj::Vec<T, N>::Zero();
std::uint32_t g_ticks = 0;
std::uint32_t g_faults = 0;
fj::pil::TickCost g_cost;
std::atomic<bool> g_done{false};

}  // namespace

// The loop tick. Context: interrupt (SysTick).
extern "C" void SysTick_Handler() {
  if (g_done.load(std::memory_order_relaxed)) return;
  const std::uint32_t start = fj::board::systick_value();
  const T t_s = static_cast<T>(g_ticks) * static_cast<T>(kPeriod_s);
  const fj::TorqueCommand<T, N> cmd = g_law.step(g_sensor, t_s);
  g_command_Nm = cmd.tau_Nm;
  if (cmd.fault != fj::StepFault::kNone) ++g_faults;
#ifdef FJ_CHAIN_WITH_MONITOR
  const std::uint32_t monitor_start = fj::board::systick_value();
  g_command_Nm = g_monitor.react(g_sensor, cmd.tau_Nm, g_ticks);
  if (g_monitor.reacting()) ++g_faults;  // a tracking tick must not trip it
  g_monitor_cost.add(monitor_start, fj::board::systick_value(), kCountsPerPeriod,
                     fj::board::systick_interrupt_pending());
#endif
  g_cost.add(start, fj::board::systick_value(), kCountsPerPeriod, fj::board::systick_interrupt_pending());
  if (++g_ticks == kTicks) g_done.store(true, std::memory_order_release);
}

int main() {
  if (!g_law.config_status().ok()) return 1;
#ifdef FJ_CHAIN_WITH_MONITOR
  if (!g_monitor.valid()) return 1;
#endif
  // The measurement: on the reference at 1.5 s (mid-move, moving), springs holding gravity.
  const fj::TrajectorySample<T, N> d = fj::test::arm_move<T, N>().sample(T(1.5));
  g_sensor.ql_rad = d.q_rad + fj::Vec<T, N>::Constant(T(1e-3));
  g_sensor.dql_rad_s = d.dq_rad_s;
  g_sensor.qm_rad = g_sensor.ql_rad + g_arm.gravity(g_sensor.ql_rad).cwiseQuotient(g_arm.stiffness_Nm_per_rad);
  g_sensor.dqm_rad_s = d.dq_rad_s;
  fj::board::systick_start(kCountsPerPeriod);
  while (!g_done.load(std::memory_order_acquire)) asm volatile("wfi");
  fj::board::systick_stop();
  auto& c = fj::board::console();
  c.text("PIL_SUMMARY {\"period_s\":0.001,\"scalar\":\"").text(sizeof(T) == 4 ? "float" : "double")
      .text("\",\"law\":\"").text(kLawName).text("\",\"joints\":").u64(N).text(",\"ticks\":").u64(g_ticks)
      .text(",\"faults\":").u64(g_faults).text(",\"tick_cost\":{\"core_clock_hz\":").u64(fj::board::kCoreClock_hz)
      .text(",\"samples\":").u64(g_cost.samples).text(",\"sum_counts\":").u64(g_cost.sum_counts)
      .text(",\"max_counts\":").u64(g_cost.max_counts).text(",\"min_counts\":").u64(g_cost.min_counts)
      .text(",\"overruns\":").u64(g_cost.overruns).text("}");
#ifdef FJ_CHAIN_WITH_MONITOR
  c.text(",\"observer_cost\":{\"core_clock_hz\":").u64(fj::board::kCoreClock_hz)
      .text(",\"samples\":").u64(g_monitor_cost.samples).text(",\"sum_counts\":").u64(g_monitor_cost.sum_counts)
      .text(",\"max_counts\":").u64(g_monitor_cost.max_counts).text(",\"min_counts\":").u64(g_monitor_cost.min_counts)
      .text(",\"overruns\":").u64(g_monitor_cost.overruns).text("}");
#endif
  c.text("}\n");
  return g_faults == 0 ? 0 : 1;
}
