// Processor-in-the-loop image: the firmware as it runs on a board. FirmwareLoop, with the paper
// scenario's controller in the image's scalar (float on M4F, double on M7), runs in the SysTick
// interrupt (the loop context) at the scenario's rate and talks CANSimple on an in-memory CAN
// bus (StaticCanBus: the ideal wire, heap-free) to the simulated hardware: the plant (RK4,
// double), two ODrive-like drives and two link encoders (HardwareRig, the same code fj-sim's
// firmware path runs), which run in the background between ticks on the same core.
//
// The run is fj-sim's firmware path, step for step (host_sim/include/fj/sim/firmware_path.hpp):
// boot (Boot -> WaitForDrives -> Enable -> Run) against the braked rig, the tick that enters Run
// is tick 0 of the run, then each tick is followed by one period of the rig. At the end the
// image prints one machine-readable line
//   PIL_SUMMARY {json}
// and the first FJ_PIL_TRACE_TICKS ticks of the run as `PIL_TRACE t el_1 el_2 tau_1 tau_2 k`
// lines, and exits through semihosting (status 0: run complete; 1: the loop left Run, did not
// boot, or the plant diverged).
//
// Compile-time selection (tests/pil/CMakeLists.txt): FJ_PIL_SCALAR, FJ_PIL_SCENARIO,
// FJ_PIL_DURATION_S, FJ_PIL_TRACE_TICKS.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <optional>
#include <type_traits>

#include "controller_setup.hpp"
#include "fj/board/console.hpp"
#include "fj/board/systick.hpp"
#include "fj/loop/firmware_loop.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"
#include "fj/protocol/odrive_drive_bus.hpp"
#include "fj/sim/firmware_path_config.hpp"
#include "fj/sim/hardware_rig.hpp"
#include "fj/sim/plant.hpp"
#include "fj/sim/static_can_bus.hpp"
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
// The firmware's node plus a drive and a link encoder per joint. Depth 32: a tick receives 4
// frames (plus a heartbeat per drive every 100 ms) and a drive at most 2, so nothing overruns;
// the summary reports overruns anyway.
using Bus = fj::sim::StaticCanBus<1 + 2 * 2, 32>;
using Rig = fj::sim::HardwareRig<PlantModel, Bus>;
// The drives speak the scenario's protocol (CANSimple, or CiA 402: the firmware then produces
// SYNC), chosen at compile time. On the concrete endpoint type (final): the tick calls the bus
// directly, no virtual dispatch.
constexpr bool kCia402 = kScenario.hardware.drive_protocol == fj::sim::DriveProtocol::kCia402;
using Drives = std::conditional_t<kCia402, fj::protocol::cia402::Cia402DriveBus<2>,
                                  fj::protocol::odrive::OdriveDriveBus<2>>;
using Loop = fj::FirmwareLoop<Controller, Drives, Bus::Endpoint>;
static_assert(kScenario.hardware.ideal_wire(),
              "the PIL image models the ideal wire only (StaticCanBus): no bitrate, latency or loss");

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
// As fj-sim's FirmwarePath: boot must reach Run within this many ticks.
constexpr std::uint32_t kMaxBootTicks = 5000;

// Handshake between the rig (background) and the tick (SysTick): the rig publishes its frames
// for the coming tick and sets kMeasurementReady; the tick runs the loop (which reads them from
// the bus and sends its commands) and sets kCommandReady. A tick that finds the rig not ready
// (the plant is slower than the period on this core) does nothing and is counted: simulated
// time advances only with loop ticks. The handshake also serialises every access to the bus.
enum : std::uint32_t { kMeasurementReady = 0, kCommandReady = 1 };
struct Mailbox {
  T k_before = T(0);
  std::atomic<std::uint32_t> state{kCommandReady};
};

const fj::sim::FirmwarePathConfig<2> g_path = fj::sim::firmware_path_config<2>(
    kScenario.hardware, kScenario.period_s, kScenario.plant_substeps);
Controller g_controller = Setup::make(kScenario);  // built by a static constructor
Bus g_bus;
Bus::Endpoint& g_firmware_endpoint = g_bus.attach("firmware");  // first, as in fj-sim
template <class D>
D make_drives(const fj::sim::HardwareRigOptions<2>& rig) {
  if constexpr (std::is_same_v<D, fj::protocol::cia402::Cia402DriveBus<2>>)
    return D(rig.layout.drive_node_ids, rig.cia402);
  else
    return D(rig.layout.drive_node_ids);
}
Drives g_drives = make_drives<Drives>(g_path.rig);
Loop g_loop(fj::sim::cast_loop_options<T>(g_path.loop), g_controller, g_drives, g_firmware_endpoint);
std::optional<Rig> g_rig;  // built in main(): its construction publishes the first frames
Mailbox g_mailbox;
fj::Tick g_tick_index = 0;
std::uint32_t g_plant_late_ticks = 0;
fj::pil::TickCost g_tick_cost;       // ticks in Run (controller, decode, limits, send)
fj::pil::TickCost g_boot_tick_cost;  // ticks before Run

struct TraceRow {
  double t_s, el_rad[2], tau_Nm[2], k;
};
TraceRow g_trace[kTraceTicks > 0 ? kTraceTicks : 1];

}  // namespace

// The loop tick. Context: interrupt (SysTick), the only caller of g_loop.
extern "C" void SysTick_Handler() {
  const std::uint32_t start = fj::board::systick_value();
  if (g_mailbox.state.load(std::memory_order_acquire) != kMeasurementReady) {
    ++g_plant_late_ticks;
    return;
  }
  g_mailbox.k_before = g_controller.k_status().k;
  g_loop.tick(g_tick_index++);
  fj::pil::TickCost& cost = g_loop.state() == fj::LoopState::kRun ? g_tick_cost : g_boot_tick_cost;
  cost.add(start, fj::board::systick_value(), kCountsPerPeriod,
           fj::board::systick_interrupt_pending());
  g_mailbox.state.store(kCommandReady, std::memory_order_release);
}

namespace {

void publish() { g_mailbox.state.store(kMeasurementReady, std::memory_order_release); }

// Sleeps until the tick has run. Interrupts are masked from the check to the WFI: a tick that
// completes in that window would otherwise leave the core asleep until the next SysTick. A
// pending interrupt wakes WFI even while masked (Armv7-M ARM B1.5.19); it runs at `cpsie i`.
void wait_for_tick() {
  for (;;) {
    asm volatile("cpsid i" ::: "memory");
    if (g_mailbox.state.load(std::memory_order_acquire) == kCommandReady) break;
    asm volatile("wfi");
    asm volatile("cpsie i" ::: "memory");
  }
  asm volatile("cpsie i" ::: "memory");
}

fj::board::Console& cost_json(fj::board::Console& c, const fj::pil::TickCost& k) {
  return c.text("{\"core_clock_hz\":").u64(fj::board::kCoreClock_hz)
      .text(",\"samples\":").u64(k.samples).text(",\"sum_counts\":").u64(k.sum_counts)
      .text(",\"max_counts\":").u64(k.max_counts).text(",\"min_counts\":").u64(k.min_counts)
      .text(",\"overruns\":").u64(k.overruns).text("}");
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
  Plant::State x0;
  x0.ql_rad << kScenario.ql0_rad[0], kScenario.ql0_rad[1];
  x0.dql_rad_s << kScenario.dql0_rad_s[0], kScenario.dql0_rad_s[1];
  x0.qm_rad = kScenario.qm0_static ? plant.static_motor_position(x0.ql_rad)
                                   : Vec<double, 2>(kScenario.qm0_rad[0], kScenario.qm0_rad[1]);
  x0.dqm_rad_s << kScenario.dqm0_rad_s[0], kScenario.dqm0_rad_s[1];
  Rig& rig = g_rig.emplace(g_bus, plant, x0, g_path.rig);
  const std::uint64_t period_us = g_path.period_us;

  const char* stop_reason = "";
  fj::ConfigStatus config = g_loop.config_status();
  if (config.ok()) config = rig.config_status();
  if (config.ok()) config = g_bus.config_status();
  if (config.ok() && period_us == 0) config = {fj::ConfigError::kOutOfRange, "control.period_s"};

  const double t_end_s = static_cast<double>(kTicks - 1) * kScenario.period_s;
  const double window_start_s = std::fmax(0.0, t_end_s - kErrorWindow_s + 0.5 * kScenario.period_s);
  double sum_sq[2] = {0, 0}, max_abs_err[2] = {0, 0}, max_abs_tau[2] = {0, 0};
  std::uint32_t window_rows = 0, rows = 0, boot_ticks = 0;
  bool running = false;

  if (config.ok()) {
    rig.set_brake(true);
    publish();
    fj::board::systick_start(kCountsPerPeriod);
    // Boot against the braked rig, as fj-sim's FirmwarePath does.
    for (; boot_ticks < kMaxBootTicks; ++boot_ticks) {
      wait_for_tick();
      if (g_loop.state() == fj::LoopState::kRun) {
        running = true;
        break;
      }
      rig.advance(period_us);
      publish();
    }
    if (!running) stop_reason = "the loop did not reach Run during boot";
    rig.set_brake(false);
  }
  while (running && rows < kTicks) {
    if (rows > 0) wait_for_tick();
    if (g_loop.state() != fj::LoopState::kRun) {
      stop_reason = "the loop left Run";
      break;
    }
    const double t_s = static_cast<double>(rows) * kScenario.period_s;
    const Vec<double, 2> tau_Nm = g_loop.last_torque_Nm().template cast<double>();
    const Vec<double, 2> el_rad =
        rig.state().ql_rad - g_controller.last().desired.q_rad.template cast<double>();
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
    rig.advance(period_us);
    if (!rig.state().finite()) {
      stop_reason = "plant state not finite";
      break;
    }
    if (rows < kTicks) publish();
  }
  fj::board::systick_stop();

  double rms[2];
  for (int j = 0; j < 2; ++j) rms[j] = window_rows ? std::sqrt(sum_sq[j] / window_rows) : 0.0;
  const auto& ks = g_controller.k_status();
  const fj::LoopStats& st = g_loop.stats();
  const bool complete = config.ok() && rows == kTicks;
  auto& c = fj::board::console();
  c.text("PIL_SUMMARY {\"scenario\":\"").text(kScenario.name).text("\",\"scalar\":\"")
      .text(sizeof(T) == 4 ? "float" : "double").text("\",\"path\":\"firmware\",\"ticks\":")
      .u64(rows).text(",\"period_s\":").real(kScenario.period_s)
      .text(",\"duration_s\":").real(kDuration_s).text(",\"error_window_s\":").real(kErrorWindow_s)
      .text(",\"rms_error_rad\":");
  json_array(c, rms).text(",\"max_abs_error_rad\":");
  json_array(c, max_abs_err).text(",\"max_abs_torque_Nm\":");
  json_array(c, max_abs_tau).text(",\"min_abs_k\":").real(static_cast<double>(ks.min_abs_k))
      .text(",\"k_final\":").real(static_cast<double>(ks.k))
      .text(",\"k_zero_events\":").u64(ks.zero_events)
      .text(",\"complete\":").text(complete ? "true" : "false")
      .text(",\"stop_reason\":\"").text(config.ok() ? stop_reason : config.field)
      .text("\",\"firmware\":{\"boot_ticks\":").u64(boot_ticks)
      .text(",\"final_state\":\"").text(fj::describe(g_loop.state()))
      .text("\",\"latched_fault\":").u64(static_cast<std::uint64_t>(g_loop.latched_fault()))
      .text(",\"frames_received\":").u64(st.frames_received)
      .text(",\"frames_accepted\":").u64(st.frames_accepted)
      .text(",\"frames_rejected\":").u64(st.frames_rejected)
      .text(",\"frames_sent\":").u64(st.frames_sent)
      .text(",\"send_busy\":").u64(st.send_busy).text(",\"send_error\":").u64(st.send_error)
      .text(",\"link_frames_lost\":").u64(st.link_frames_lost)
      .text(",\"missed_ticks\":").u64(st.missed_ticks)
      .text(",\"bus_rx_overruns\":").u64(g_firmware_endpoint.rx_overrun_count())
      .text("},\"plant_late_ticks\":").u64(g_plant_late_ticks).text(",\"tick_cost\":");
  cost_json(c, g_tick_cost).text(",\"boot_tick_cost\":");
  cost_json(c, g_boot_tick_cost).text("}\n");
  for (std::uint32_t i = 0; i < kTraceTicks && i < rows; ++i) {
    const TraceRow& r = g_trace[i];
    c.text("PIL_TRACE ").real(r.t_s).text(" ").real(r.el_rad[0]).text(" ").real(r.el_rad[1])
        .text(" ").real(r.tau_Nm[0]).text(" ").real(r.tau_Nm[1]).text(" ").real(r.k).text("\n");
  }
  c.flush();
  return complete ? 0 : 1;
}
