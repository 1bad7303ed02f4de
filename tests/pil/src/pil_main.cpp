// Processor-in-the-loop image: the paper scenario's controller runs in the SysTick interrupt
// (the loop context) at the scenario's rate, in the image's scalar (float on M4F, double on
// M7); the plant (fj::sim::Plant, RK4, double) runs in the background between ticks on the same
// core, standing in for the arm. At the end the image prints one machine-readable line
//   PIL_SUMMARY {json}
// and the first FJ_PIL_TRACE_TICKS ticks as `PIL_TRACE t el_1 el_2 tau_1 tau_2 k` lines, and
// exits through semihosting (status 0: run complete; 1: controller fault or plant diverged).
//
// Compile-time selection (tests/pil/CMakeLists.txt): FJ_PIL_SCALAR, FJ_PIL_SCENARIO,
// FJ_PIL_DURATION_S, FJ_PIL_TRACE_TICKS.
#include <atomic>
#include <cmath>
#include <cstdint>

#include "controller_setup.hpp"
#include "fj/board/console.hpp"
#include "fj/board/systick.hpp"
#include "fj/sim/plant.hpp"
#include "paper_scenarios.hpp"
#include "tick_cost.hpp"

namespace {

using T = FJ_PIL_SCALAR;
using fj::Vec;
constexpr const fj::pil::ScenarioConfig& kScenario = fj::pil::FJ_PIL_SCENARIO;
using Setup = fj::pil::ControllerFor<T, kScenario.controller>;
using Controller = Setup::type;
using PlantModel = fj::TwoLinkPlanarArm<double>;
using Plant = fj::sim::Plant<PlantModel>;

constexpr double kDuration_s = FJ_PIL_DURATION_S;
constexpr auto kTicks = static_cast<std::uint32_t>(kDuration_s / kScenario.period_s + 0.5);
constexpr std::uint32_t kTraceTicks = FJ_PIL_TRACE_TICKS <= kTicks ? FJ_PIL_TRACE_TICKS : kTicks;
constexpr auto kRate_hz = static_cast<std::uint32_t>(1.0 / kScenario.period_s + 0.5);
static_assert(kRate_hz * kScenario.period_s > 0.999999 && kRate_hz * kScenario.period_s < 1.000001,
              "the period must be a whole number of hertz");
static_assert(fj::board::kCoreClock_hz % kRate_hz == 0, "loop rate must divide the core clock");
constexpr std::uint32_t kCountsPerPeriod = fj::board::systick_counts_per_period(kRate_hz);
static_assert(kCountsPerPeriod - 1 <= fj::board::kSysTickMaxReload);
// fj-sim's error window: the last 5 s of the run (the whole run when shorter).
constexpr double kErrorWindow_s = 5.0;

// Handshake between the plant (background) and the tick (SysTick): the plant publishes a
// measurement and sets kMeasurementReady; the tick consumes it, publishes the command and sets
// kCommandReady. A tick that finds no fresh measurement (the plant is slower than the period on
// this core) does nothing and is counted: simulated time advances only with controller steps.
enum : std::uint32_t { kMeasurementReady = 0, kCommandReady = 1 };
struct Mailbox {
  fj::JointMeasurement<T, 2> measurement{};
  Vec<T, 2> tau_Nm = Vec<T, 2>::Zero();
  Vec<T, 2> q_desired_rad = Vec<T, 2>::Zero();
  T k_before = T(0);
  fj::StepFault fault = fj::StepFault::kNone;
  std::atomic<std::uint32_t> state{kCommandReady};
};

Controller g_controller = Setup::make(kScenario);  // built by a static constructor
Mailbox g_mailbox;
std::uint32_t g_tick_index = 0;
std::uint32_t g_plant_late_ticks = 0;
fj::pil::TickCost g_tick_cost;

struct TraceRow {
  double t_s, el_rad[2], tau_Nm[2], k;
};
TraceRow g_trace[kTraceTicks > 0 ? kTraceTicks : 1];

}  // namespace

// The loop tick. Context: interrupt (SysTick), the only writer of g_controller.
extern "C" void SysTick_Handler() {
  const std::uint32_t start = fj::board::systick_value();
  if (g_mailbox.state.load(std::memory_order_acquire) != kMeasurementReady) {
    ++g_plant_late_ticks;
    return;
  }
  const T t_s = static_cast<T>(g_tick_index) * static_cast<T>(kScenario.period_s);
  g_mailbox.k_before = g_controller.k_status().k;
  const fj::TorqueCommand<T, 2> cmd = g_controller.step(g_mailbox.measurement, t_s);
  g_mailbox.tau_Nm = cmd.tau_Nm;
  g_mailbox.fault = cmd.fault;
  g_mailbox.q_desired_rad = g_controller.last().desired.q_rad;
  ++g_tick_index;
  g_tick_cost.add(start, fj::board::systick_value(), kCountsPerPeriod,
                  fj::board::systick_interrupt_pending());
  g_mailbox.state.store(kCommandReady, std::memory_order_release);
}

namespace {

void publish(const Plant::State& x) {
  g_mailbox.measurement = {x.ql_rad.cast<T>(), x.dql_rad_s.cast<T>(), x.qm_rad.cast<T>(),
                           x.dqm_rad_s.cast<T>()};
  g_mailbox.state.store(kMeasurementReady, std::memory_order_release);
}

template <int N>
fj::board::Console& json_array(fj::board::Console& c, const double (&v)[N]) {
  c.text("[");
  for (int i = 0; i < N; ++i) (i ? c.text(",") : c).real(v[i]);
  return c.text("]");
}

}  // namespace

int main() {
  const Plant plant(fj::pil::build_model_double(kScenario), fj::sim::PlantOptions<double, 2>{});
  Plant::State x;
  x.ql_rad << kScenario.ql0_rad[0], kScenario.ql0_rad[1];
  x.dql_rad_s << kScenario.dql0_rad_s[0], kScenario.dql0_rad_s[1];
  x.qm_rad = kScenario.qm0_static ? plant.static_motor_position(x.ql_rad)
                                  : Vec<double, 2>(kScenario.qm0_rad[0], kScenario.qm0_rad[1]);
  x.dqm_rad_s << kScenario.dqm0_rad_s[0], kScenario.dqm0_rad_s[1];
  const double h_s = kScenario.period_s / kScenario.plant_substeps;

  const double t_end_s = static_cast<double>(kTicks - 1) * kScenario.period_s;
  const double window_start_s = std::fmax(0.0, t_end_s - kErrorWindow_s + 0.5 * kScenario.period_s);
  double sum_sq[2] = {0, 0}, max_abs_err[2] = {0, 0}, max_abs_tau[2] = {0, 0};
  std::uint32_t window_rows = 0, rows = 0;
  const char* stop_reason = "";
  bool config_ok = g_controller.config_status().ok();

  publish(x);
  fj::board::systick_start(kCountsPerPeriod);
  while (config_ok && rows < kTicks) {
    while (g_mailbox.state.load(std::memory_order_acquire) != kCommandReady) asm volatile("wfi");
    if (g_mailbox.fault != fj::StepFault::kNone) {
      stop_reason = fj::describe(g_mailbox.fault);
      break;
    }
    const double t_s = static_cast<double>(rows) * kScenario.period_s;
    const Vec<double, 2> tau_Nm = g_mailbox.tau_Nm.template cast<double>();
    const Vec<double, 2> el_rad = x.ql_rad - g_mailbox.q_desired_rad.template cast<double>();
    for (int j = 0; j < 2; ++j) {
      max_abs_tau[j] = std::fmax(max_abs_tau[j], std::fabs(tau_Nm(j)));
      if (t_s >= window_start_s) {
        sum_sq[j] += el_rad(j) * el_rad(j);
        max_abs_err[j] = std::fmax(max_abs_err[j], std::fabs(el_rad(j)));
      }
    }
    if (t_s >= window_start_s) ++window_rows;
    if (rows < kTraceTicks)
      g_trace[rows] = {t_s, {el_rad(0), el_rad(1)}, {tau_Nm(0), tau_Nm(1)},
                       static_cast<double>(g_mailbox.k_before)};
    ++rows;
    for (int s = 0; s < kScenario.plant_substeps; ++s) x = plant.step(x, tau_Nm, h_s);
    if (!x.finite()) {
      stop_reason = "plant state not finite";
      break;
    }
    if (rows < kTicks) publish(x);
  }
  fj::board::systick_stop();

  double rms[2];
  for (int j = 0; j < 2; ++j) rms[j] = window_rows ? std::sqrt(sum_sq[j] / window_rows) : 0.0;
  const auto& ks = g_controller.k_status();
  const bool complete = config_ok && rows == kTicks;
  auto& c = fj::board::console();
  c.text("PIL_SUMMARY {\"scenario\":\"").text(kScenario.name).text("\",\"scalar\":\"")
      .text(sizeof(T) == 4 ? "float" : "double").text("\",\"ticks\":").u64(rows)
      .text(",\"period_s\":").real(kScenario.period_s)
      .text(",\"duration_s\":").real(kDuration_s).text(",\"error_window_s\":").real(kErrorWindow_s)
      .text(",\"rms_error_rad\":");
  json_array(c, rms).text(",\"max_abs_error_rad\":");
  json_array(c, max_abs_err).text(",\"max_abs_torque_Nm\":");
  json_array(c, max_abs_tau).text(",\"min_abs_k\":").real(static_cast<double>(ks.min_abs_k))
      .text(",\"k_final\":").real(static_cast<double>(ks.k))
      .text(",\"k_zero_events\":").u64(ks.zero_events)
      .text(",\"complete\":").text(complete ? "true" : "false")
      .text(",\"stop_reason\":\"").text(config_ok ? stop_reason : "invalid configuration")
      .text("\",\"plant_late_ticks\":").u64(g_plant_late_ticks)
      .text(",\"tick_cost\":{\"core_clock_hz\":").u64(fj::board::kCoreClock_hz)
      .text(",\"samples\":").u64(g_tick_cost.samples)
      .text(",\"sum_counts\":").u64(g_tick_cost.sum_counts)
      .text(",\"max_counts\":").u64(g_tick_cost.max_counts)
      .text(",\"min_counts\":").u64(g_tick_cost.min_counts)
      .text(",\"overruns\":").u64(g_tick_cost.overruns).text("}}\n");
  for (std::uint32_t i = 0; i < kTraceTicks && i < rows; ++i) {
    const TraceRow& r = g_trace[i];
    c.text("PIL_TRACE ").real(r.t_s).text(" ").real(r.el_rad[0]).text(" ").real(r.el_rad[1])
        .text(" ").real(r.tau_Nm[0]).text(" ").real(r.tau_Nm[1]).text(" ").real(r.k).text("\n");
  }
  c.flush();
  return complete ? 0 : 1;
}
