// Controller image: what the firmware's tick costs in flash, RAM and stack, without the plant
// or report formatting of the PIL image. The selected controller (FJ_PIL_SCENARIO, scalar
// FJ_PIL_SCALAR) steps in the SysTick interrupt on the measurement found in a sensor buffer
// (here written once from the scenario's initial state; on a board, by the CAN and encoder
// drivers) and writes the command to an output buffer. After FJ_CTRL_TICKS ticks it prints
//   CTRL_IMAGE ticks=N faults=F
// and exits with status 0 (1 if the configuration was rejected).
#include <atomic>
#include <cstdint>

#include "controller_setup.hpp"
#include "fj/board/console.hpp"
#include "fj/board/systick.hpp"
#include "paper_scenarios.hpp"

namespace {

using T = FJ_PIL_SCALAR;
constexpr const fj::pil::ScenarioConfig& kScenario = fj::pil::FJ_PIL_SCENARIO;
using Setup = fj::pil::ControllerFor<T, kScenario.controller>;
constexpr auto kRate_hz = static_cast<std::uint32_t>(1.0 / kScenario.period_s + 0.5);
constexpr std::uint32_t kCountsPerPeriod = fj::board::systick_counts_per_period(kRate_hz);
constexpr std::uint32_t kTicks = FJ_CTRL_TICKS;

Setup::type g_controller = Setup::make(kScenario);
fj::JointMeasurement<T, 2> g_sensor{};   // written by drivers (here: once, by main)
fj::Vec<T, 2> g_command_Nm = fj::Vec<T, 2>::Zero();  // read by the drive transmit path
std::uint32_t g_ticks = 0;
std::uint32_t g_faults = 0;
std::atomic<bool> g_done{false};

}  // namespace

// The loop tick. Context: interrupt (SysTick).
extern "C" void SysTick_Handler() {
  if (g_done.load(std::memory_order_relaxed)) return;
  const T t_s = static_cast<T>(g_ticks) * static_cast<T>(kScenario.period_s);
  const fj::TorqueCommand<T, 2> cmd = g_controller.step(g_sensor, t_s);
  g_command_Nm = cmd.tau_Nm;
  if (cmd.fault != fj::StepFault::kNone) ++g_faults;
  if (++g_ticks == kTicks) g_done.store(true, std::memory_order_release);
}

int main() {
  if (!g_controller.config_status().ok()) return 1;
  const auto model = fj::pil::build_model<T>(kScenario);
  g_sensor.ql_rad << static_cast<T>(kScenario.ql0_rad[0]), static_cast<T>(kScenario.ql0_rad[1]);
  g_sensor.qm_rad = g_sensor.ql_rad +
                    model.gravity(g_sensor.ql_rad).cwiseQuotient(model.stiffness_Nm_per_rad);
  fj::board::systick_start(kCountsPerPeriod);
  while (!g_done.load(std::memory_order_acquire)) asm volatile("wfi");
  fj::board::systick_stop();
  fj::board::console().text("CTRL_IMAGE ticks=").u64(g_ticks).text(" faults=").u64(g_faults)
      .text("\n");
  return 0;
}
