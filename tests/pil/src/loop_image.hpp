#pragma once
// The closed-loop processor-in-the-loop image, for any arm: FirmwareLoop (the controller, the
// drives' protocol) in the SysTick interrupt (the loop context), talking to the simulated
// hardware over an in-memory CAN bus (StaticCanBus: the ideal wire, heap-free): the plant (RK4,
// double), a drive and a link encoder per joint (HardwareRig, the same code fj-sim's firmware
// path runs), which run in the background between ticks on the same core. pil_main.cpp
// instantiates it for the paper's arm, chain_pil_main.cpp for a serial arm from a URDF.
//
// The run is fj-sim's firmware path, step for step (host_sim/include/fj/sim/firmware_path.hpp):
// boot (Boot -> WaitForDrives -> Enable -> Run) against the braked rig, the tick that enters Run
// is tick 0 of the run, then each tick is followed by one period of the rig. At the end run()
// prints one machine-readable line
//   PIL_SUMMARY {json}
// and the first kTraceTicks ticks as `PIL_TRACE t el_1 .. el_N tau_1 .. tau_N k` lines, and
// returns the image's exit status (0: run complete; 1: the loop left Run, did not boot, or the
// plant diverged).
//
// Handshake between the rig (background) and the tick (SysTick): the rig publishes its frames
// for the coming tick and marks the measurement ready; the tick runs the loop (which reads them
// from the bus and sends its commands) and marks the command ready. A tick that finds the rig
// not ready (the plant is slower than the period on this core) does nothing and is counted
// (plant_late_ticks): simulated time advances only with loop ticks. The handshake also
// serialises every access to the bus.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <optional>
#include <type_traits>

#include "fj/board/console.hpp"
#include "fj/board/systick.hpp"
#include "fj/interaction/interaction_monitor.hpp"
#include "fj/loop/firmware_loop.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"
#include "fj/protocol/odrive_drive_bus.hpp"
#include "fj/sim/firmware_path_config.hpp"
#include "fj/sim/hardware_rig.hpp"
#include "fj/sim/plant.hpp"
#include "fj/sim/static_can_bus.hpp"
#include "tick_cost.hpp"

namespace fj::pil {

void the_period_must_be_a_whole_number_of_hertz_dividing_the_core_clock();  // never defined

// SysTick reload for a loop period, checked at compile time.
consteval std::uint32_t systick_counts_for_period(double period_s) {
  const auto rate_hz = static_cast<std::uint32_t>(1.0 / period_s + 0.5);
  const double cycles = rate_hz * period_s;
  if (!(cycles > 0.999999 && cycles < 1.000001) || board::kCoreClock_hz % rate_hz != 0 ||
      board::systick_counts_per_period(rate_hz) - 1 > board::kSysTickMaxReload)
    the_period_must_be_a_whole_number_of_hertz_dividing_the_core_clock();
  return board::systick_counts_per_period(rate_hz);
}

// The drives' protocol endpoint for the rig's layout: CANSimple, or CiA 402 (the firmware then
// produces SYNC; with hardware.cia402_boot: sdo it configures the factory-default simulated
// drives by SDO at boot from the rig's boot tables, as fj-sim's firmware path does).
template <class Drives, std::size_t N>
Drives make_drives(const sim::HardwareRigOptions<N>& rig) {
  if constexpr (std::is_same_v<Drives, protocol::cia402::Cia402DriveBus<N>>)
    return rig.cia402_sdo_boot
               ? Drives(rig.layout.drive_node_ids, rig.cia402, rig.cia402_boot_tables, rig.cia402_boot_timeouts)
               : Drives(rig.layout.drive_node_ids, rig.cia402);
  else
    return Drives(rig.layout.drive_node_ids);
}

// What the run is, for the summary and the clock.
struct RunSpec {
  const char* scenario;
  double period_s;
  double duration_s;
  // A joint torque on the plant from external_start_s for external_duration_s of the run
  // (scenario external_torques, one event); joint < 0: none.
  int external_joint = -1;
  double external_torque_Nm = 0.0;
  double external_start_s = 0.0;
  double external_duration_s = 0.0;
};

// Interaction: the loop's collision monitor type (fj/interaction/interaction_monitor.hpp; the
// default NoInteraction adds no code), handed over with take_interaction().
template <class Controller, class Drives, class PlantModel, std::uint32_t kTraceTicksMax,
          class Interaction = NoInteraction>
class LoopImage {
 public:
  using T = typename Controller::T;
  static constexpr int N = PlantModel::kDof;
  static constexpr std::size_t kJoints = static_cast<std::size_t>(N);
  // The firmware's node plus a drive and a link encoder per joint. Depth 32: a tick receives
  // 2 N frames (plus a heartbeat per drive every 100 ms) and a drive at most 2, so nothing
  // overruns for N <= 8; the summary reports overruns anyway.
  using Bus = sim::StaticCanBus<1 + 2 * kJoints, 32>;
  using Rig = sim::HardwareRig<PlantModel, Bus>;
  // On the concrete endpoint type (final): the tick calls the bus directly, no virtual dispatch.
  using Loop = FirmwareLoop<Controller, Drives, typename Bus::Endpoint, Interaction>;
  using Plant = sim::Plant<PlantModel>;
  using State = typename Plant::State;
  // fj-sim's error window: the last 5 s of the run (the whole run when shorter).
  static constexpr double kErrorWindow_s = 5.0;
  // As fj-sim's FirmwarePath: boot must reach Run within this many ticks.
  static constexpr std::uint32_t kMaxBootTicks = 5000;

  // Built by a static constructor; the firmware's endpoint attaches first, as in fj-sim.
  LoopImage(const sim::FirmwarePathConfig<kJoints>& path, Controller& controller,
            std::uint32_t counts_per_period)
      : path_(path),
        controller_(controller),
        firmware_endpoint_(bus_.attach("firmware")),
        drives_(make_drives<Drives>(path.rig)),
        loop_(sim::cast_loop_options<T>(path.loop), controller, drives_, firmware_endpoint_),
        counts_per_period_(counts_per_period) {
    // A delay-compensated law (DelayCompensatedController) predicts from the torque in force:
    // the loop's, after its limiter, as fj-sim's firmware path hands it over.
    if constexpr (requires(Controller& c, const Vec<T, N>& v) { c.take_applied_torque(v); })
      controller.take_applied_torque(loop_.last_torque_Nm());
  }

  /// Context: interrupt (SysTick), the only caller of the loop.
  void tick() {
    const std::uint32_t start = board::systick_value();
    if (state_.load(std::memory_order_acquire) != kMeasurementReady) {
      ++plant_late_ticks_;
      return;
    }
    k_before_ = controller_.k_status().k;
    loop_.tick(tick_index_++);
    TickCost& cost = loop_.state() == LoopState::kRun ? tick_cost_ : boot_tick_cost_;
    cost.add(start, board::systick_value(), counts_per_period_, board::systick_interrupt_pending());
    state_.store(kCommandReady, std::memory_order_release);
  }

  /// Context: composition root, before run().
  void take_interaction(Interaction& monitor)
    requires(Interaction::kEnabled)
  {
    loop_.take_interaction(monitor);
    monitor_ = &monitor;
  }

  /// Context: main (background). Boots, runs spec.duration_s and prints the summary and trace.
  int run(const Plant& plant, const State& x0, const RunSpec& spec) {
    const auto ticks = static_cast<std::uint32_t>(spec.duration_s / spec.period_s + 0.5);
    const std::uint32_t trace_ticks = kTraceTicksMax <= ticks ? kTraceTicksMax : ticks;
    Rig& rig = rig_.emplace(bus_, plant, x0, path_.rig);  // publishes the first frames
    const std::uint64_t period_us = path_.period_us;
    const char* stop_reason = "";
    ConfigStatus config = loop_.config_status();
    if (config.ok()) config = rig.config_status();
    if (config.ok()) config = bus_.config_status();
    if (config.ok() && period_us == 0) config = {ConfigError::kOutOfRange, "control.period_s"};

    const double t_end_s = static_cast<double>(ticks - 1) * spec.period_s;
    const double window_start_s = std::fmax(0.0, t_end_s - kErrorWindow_s + 0.5 * spec.period_s);
    double sum_sq[N] = {}, max_abs_err[N] = {}, max_abs_tau[N] = {};
    std::uint32_t window_rows = 0, rows = 0, boot_ticks = 0;
    bool running = false;
    if (config.ok()) {
      rig.set_brake(true);
      publish();
      board::systick_start(counts_per_period_);
      // Boot against the braked rig, as fj-sim's FirmwarePath does.
      for (; boot_ticks < kMaxBootTicks; ++boot_ticks) {
        wait_for_tick();
        if (loop_.state() == LoopState::kRun) {
          running = true;
          break;
        }
        rig.advance(period_us);
        publish();
      }
      if (!running) stop_reason = "the loop did not reach Run during boot";
      rig.set_brake(false);
    }
    while (running && rows < ticks) {
      if (rows > 0) wait_for_tick();
      if (loop_.state() != LoopState::kRun) {
        stop_reason = "the loop left Run";
        break;
      }
      const double t_s = static_cast<double>(rows) * spec.period_s;
      const Vec<double, N> tau_Nm = loop_.last_torque_Nm().template cast<double>();
      const Vec<double, N> el_rad =
          rig.state().ql_rad - controller_.last().desired.q_rad.template cast<double>();
      for (int j = 0; j < N; ++j) {
        max_abs_tau[j] = std::fmax(max_abs_tau[j], std::fabs(tau_Nm(j)));
        if (t_s >= window_start_s) {
          sum_sq[j] += el_rad(j) * el_rad(j);
          max_abs_err[j] = std::fmax(max_abs_err[j], std::fabs(el_rad(j)));
        }
      }
      if (t_s >= window_start_s) ++window_rows;
      if (rows < trace_ticks) {
        TraceRow& r = trace_[rows];
        r.t_s = t_s;
        for (int j = 0; j < N; ++j) r.el_rad[j] = el_rad(j), r.tau_Nm[j] = tau_Nm(j);
        r.k = static_cast<double>(k_before_);
      }
      ++rows;
      // As fj-sim's firmware path: the row's external torque, held over the coming period.
      Vec<double, N> external_Nm = Vec<double, N>::Zero();
      if (spec.external_joint >= 0 && spec.external_joint < N && t_s >= spec.external_start_s &&
          t_s < spec.external_start_s + spec.external_duration_s)
        external_Nm(spec.external_joint) = spec.external_torque_Nm;
      rig.set_external_torque(external_Nm);
      rig.advance(period_us);
      if (!rig.state().finite()) {
        stop_reason = "plant state not finite";
        break;
      }
      if (rows < ticks) publish();
    }
    board::systick_stop();

    double rms[N];
    for (int j = 0; j < N; ++j) rms[j] = window_rows ? std::sqrt(sum_sq[j] / window_rows) : 0.0;
    const auto& ks = controller_.k_status();
    const bool complete = config.ok() && rows == ticks;
    auto& c = board::console();
    c.text("PIL_SUMMARY {\"scenario\":\"").text(spec.scenario).text("\",\"scalar\":\"")
        .text(sizeof(T) == 4 ? "float" : "double").text("\",\"path\":\"firmware\",\"joints\":")
        .u64(kJoints).text(",\"ticks\":").u64(rows).text(",\"period_s\":").real(spec.period_s)
        .text(",\"duration_s\":").real(spec.duration_s)
        .text(",\"error_window_s\":").real(kErrorWindow_s).text(",\"rms_error_rad\":");
    json_array(c, rms).text(",\"max_abs_error_rad\":");
    json_array(c, max_abs_err).text(",\"max_abs_torque_Nm\":");
    json_array(c, max_abs_tau).text(",\"min_abs_k\":").real(static_cast<double>(ks.min_abs_k))
        .text(",\"k_final\":").real(static_cast<double>(ks.k))
        .text(",\"k_zero_events\":").u64(ks.zero_events)
        .text(",\"complete\":").text(complete ? "true" : "false")
        .text(",\"stop_reason\":\"").text(config.ok() ? stop_reason : config.field).text("\",");
    interaction_json(c, boot_ticks, spec.period_s);
    c.text("\"firmware\":");
    firmware_json(c, boot_ticks).text(",\"plant_late_ticks\":").u64(plant_late_ticks_)
        .text(",\"tick_cost\":");
    cost_json(c, tick_cost_).text(",\"boot_tick_cost\":");
    cost_json(c, boot_tick_cost_).text("}\n");
    for (std::uint32_t i = 0; i < trace_ticks && i < rows; ++i) {
      const TraceRow& r = trace_[i];
      c.text("PIL_TRACE ").real(r.t_s);
      for (int j = 0; j < N; ++j) c.text(" ").real(r.el_rad[j]);
      for (int j = 0; j < N; ++j) c.text(" ").real(r.tau_Nm[j]);
      c.text(" ").real(r.k).text("\n");
    }
    c.flush();
    return complete ? 0 : 1;
  }

 private:
  enum : std::uint32_t { kMeasurementReady = 0, kCommandReady = 1 };
  struct TraceRow {
    double t_s, el_rad[N], tau_Nm[N], k;
  };

  void publish() { state_.store(kMeasurementReady, std::memory_order_release); }

  // Sleeps until the tick has run. Interrupts are masked from the check to the WFI: a tick that
  // completes in that window would otherwise leave the core asleep until the next SysTick. A
  // pending interrupt wakes WFI even while masked (Armv7-M ARM B1.5.19); it runs at `cpsie i`.
  void wait_for_tick() const {
    for (;;) {
      asm volatile("cpsid i" ::: "memory");
      if (state_.load(std::memory_order_acquire) == kCommandReady) break;
      asm volatile("wfi");
      asm volatile("cpsie i" ::: "memory");
    }
    asm volatile("cpsie i" ::: "memory");
  }

  static board::Console& cost_json(board::Console& c, const TickCost& k) {
    return c.text("{\"core_clock_hz\":").u64(board::kCoreClock_hz)
        .text(",\"samples\":").u64(k.samples).text(",\"sum_counts\":").u64(k.sum_counts)
        .text(",\"max_counts\":").u64(k.max_counts).text(",\"min_counts\":").u64(k.min_counts)
        .text(",\"overruns\":").u64(k.overruns)
        .text(",\"max_sample\":").u64(k.max_sample)
        .text(",\"max_counts_after_first\":").u64(k.max_counts_after_first).text("}");
  }

  static board::Console& json_array(board::Console& c, const double (&v)[N]) {
    c.text("[");
    for (int i = 0; i < N; ++i) (i ? c.text(",") : c).real(v[i]);
    return c.text("]");
  }

  // The keys run_pil.py compares with fj-sim's summary.firmware.
  board::Console& firmware_json(board::Console& c, std::uint32_t boot_ticks) const {
    const LoopStats& st = loop_.stats();
    c.text("{\"boot_ticks\":").u64(boot_ticks)
        .text(",\"final_state\":\"").text(describe(loop_.state()))
        .text("\",\"latched_fault\":").u64(static_cast<std::uint64_t>(loop_.latched_fault()))
        .text(",\"frames_received\":").u64(st.frames_received)
        .text(",\"frames_accepted\":").u64(st.frames_accepted)
        .text(",\"frames_rejected\":").u64(st.frames_rejected)
        .text(",\"frames_sent\":").u64(st.frames_sent)
        .text(",\"send_busy\":").u64(st.send_busy).text(",\"send_error\":").u64(st.send_error)
        .text(",\"link_frames_lost\":").u64(st.link_frames_lost)
        .text(",\"missed_ticks\":").u64(st.missed_ticks)
        .text(",\"bus_rx_overruns\":").u64(firmware_endpoint_.rx_overrun_count());
    boot_json(c);
    return c.text("}");
  }

  // The collision monitor's counters and events, as fj-sim's summary.interaction (event times
  // from the tick that entered Run).
  void interaction_json(board::Console& c, std::uint32_t run_tick0, double period_s) const {
    if constexpr (Interaction::kEnabled) {
      if (monitor_ == nullptr) return;
      c.text("\"interaction\":{\"contact_events\":").u64(monitor_->contact_events())
          .text(",\"collision_events\":").u64(monitor_->collision_events())
          .text(",\"reactions\":").u64(monitor_->reactions())
          .text(",\"events_dropped\":").u64(monitor_->events_dropped()).text(",\"events\":[");
      for (int e = 0; e < monitor_->event_count(); ++e) {
        const InteractionEvent& ev = monitor_->event(e);
        (e ? c.text(",") : c).text("{\"t_s\":").real(static_cast<double>(ev.tick - run_tick0) * period_s)
            .text(",\"joint\":").u64(static_cast<std::uint64_t>(ev.joint))
            .text(",\"level\":\"").text(describe(ev.level)).text("\"}");
      }
      c.text("]},");
    }
  }

  // Boot by SDO: fj-sim's firmware.cia402_boot keys (host_sim/include/fj/sim/cia402_boot_json.hpp).
  void boot_json(board::Console& c) const {
    if constexpr (requires { drives_.sdo_boot(); }) {
      if (!drives_.sdo_boot()) return;
      c.text(",\"cia402_boot\":[");
      for (std::size_t j = 0; j < kJoints; ++j) {
        const auto& b = drives_.boot(j);
        (j ? c.text(",") : c).text("{\"node\":").u64(b.node())
            .text(",\"phase\":\"").text(describe(b.phase()))
            .text("\",\"boot_ticks\":").u64(b.boot_ticks())
            .text(",\"restarts\":").u64(b.restarts()).text(",\"retries\":").u64(b.retries())
            .text(",\"sdo_frames_sent\":").u64(b.sdo().frames_sent())
            .text(",\"sdo_frames_received\":").u64(b.sdo().frames_received())
            .text(",\"fault\":\"").text(b.faulted() ? protocol::canopen::format_boot_fault(b.fault()).data() : "")
            .text("\"}");
      }
      c.text("]");
    }
  }

  const sim::FirmwarePathConfig<kJoints>& path_;
  Controller& controller_;
  const Interaction* monitor_ = nullptr;
  Bus bus_;
  typename Bus::Endpoint& firmware_endpoint_;
  Drives drives_;
  Loop loop_;
  std::optional<Rig> rig_;  // built in run(): its construction publishes the first frames
  std::atomic<std::uint32_t> state_{kCommandReady};
  T k_before_ = T(0);  // k as the tick found it (the trace's k column)
  Tick tick_index_ = 0;
  std::uint32_t counts_per_period_;
  std::uint32_t plant_late_ticks_ = 0;
  TickCost tick_cost_;       // ticks in Run (controller, decode, limits, send)
  TickCost boot_tick_cost_;  // ticks before Run
  TraceRow trace_[kTraceTicksMax > 0 ? kTraceTicksMax : 1];
};

}  // namespace fj::pil
