// One full firmware tick through the simulated bus: FirmwareLoop::tick() of
// the paper scenarios' firmware path (drain the frames the simulated drives and link encoders
// sent, decode, supervise, step the controller, limit, send the torques), composed exactly as
// fj-sim composes it (fj::sim::FirmwarePath). Between ticks the rig (plant RK4 x substeps, the
// drives, the encoders, the bus) advances one period; that is the simulated hardware, not the
// firmware, so it is excluded from the time.
// Method: manual timing. Each iteration reads steady_clock around path.tick() alone (clock read
// overhead, ~20 ns on this class of machine, is included in the figure), then advances the rig
// untimed. Counters: heap allocations per tick and per rig advance, each counted around that
// call alone; the rig (std::deque queues in SimCanBus) may allocate. Through the simulated
// bus the tick's own send() lands in SimCanBus's std::deque, which allocates a block every few
// frames: that is reported as measured, and the "LoopTickAlone" variant below times the same
// tick with a fixed transmit mailbox in front of the simulated bus (must be 0 allocations).
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

#include "alloc_counter.hpp"
#include "staging_can_bus.hpp"
#include "fj/control/adaptive_controller.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/firmware_path.hpp"
#include "fj/sim/scenario.hpp"

namespace fj::bench {
namespace {

using Arm = TwoLinkPlanarArm<double>;

sim::Scenario scenario(const char* name) {
  sim::Scenario s = sim::load_scenario(sim::resolve_scenario_path(name));
  s.path = "firmware";
  return s;
}

template <class Controller>
void run_ticks(benchmark::State& state, const sim::Scenario& sc, Controller& ctrl) {
  const Arm truth = sim::build_model<Arm>(sc.model);
  sim::FirmwarePath<Arm, Controller> path(sc, truth, ctrl);
  std::size_t tick_allocs = 0;
  std::size_t rig_allocs = 0;
  for (auto _ : state) {
    {
      fj::test::NoHeapScope heap;  // armed outside the timed interval
      const auto t0 = std::chrono::steady_clock::now();
      path.tick();
      const auto t1 = std::chrono::steady_clock::now();
      tick_allocs += heap.allocations();
      state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    }
    fj::test::NoHeapScope rig_heap;
    path.advance();
    rig_allocs += rig_heap.allocations();
  }
  report_allocations(state, "allocs_per_call", tick_allocs);
  report_allocations(state, "rig_allocs_per_advance", rig_allocs);
  if (path.loop().state() != LoopState::kRun) state.SkipWithError("the firmware loop left Run");
}

// The loop tick alone: the same composition as FirmwarePath, but the loop sends into a fixed
// mailbox (StagingCanBus) that is flushed to the simulated bus after the timed call, so the
// simulated bus's std::deque transmit queue is not charged to the tick.
template <class Controller>
void run_ticks_alone(benchmark::State& state, const sim::Scenario& sc, Controller& ctrl) {
  constexpr std::size_t N = 2;
  const Arm truth = sim::build_model<Arm>(sc.model);
  const sim::FirmwarePathConfig<N> cfg = sim::build_firmware_path_config<N>(sc);
  sim::SimCanBus bus(cfg.bus);
  StagingCanBus mailbox(bus.attach("firmware"));
  sim::HardwareRig<Arm> rig(bus, sim::Plant<Arm>(truth, sim::build_plant_options<2>(sc.plant)),
                            sim::build_initial_state<2>(sc.initial), cfg.rig);
  protocol::odrive::OdriveDriveBus<N> drives(cfg.loop.bus.drive_node_ids);
  FirmwareLoop<Controller, decltype(drives)> loop(cfg.loop, ctrl, drives, mailbox);
  // Boot as FirmwarePath does: against the braked rig until the loop enters Run.
  rig.set_brake(true);
  Tick k = 0;
  for (; k < 5000 && loop.state() != LoopState::kRun; ++k) {
    loop.tick(k);
    mailbox.flush();
    if (loop.state() != LoopState::kRun) rig.advance(cfg.period_us);
  }
  rig.set_brake(false);
  if (loop.state() != LoopState::kRun) {
    state.SkipWithError("the firmware loop did not reach Run during boot");
    return;
  }
  rig.advance(cfg.period_us);
  std::size_t tick_allocs = 0;
  std::size_t rig_allocs = 0;
  for (auto _ : state) {
    {
      fj::test::NoHeapScope heap;
      const auto t0 = std::chrono::steady_clock::now();
      loop.tick(k++);
      const auto t1 = std::chrono::steady_clock::now();
      tick_allocs += heap.allocations();
      state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    }
    fj::test::NoHeapScope rig_heap;
    mailbox.flush();
    rig.advance(cfg.period_us);
    rig_allocs += rig_heap.allocations();
  }
  report_allocations(state, "allocs_per_call", tick_allocs);
  report_allocations(state, "rig_allocs_per_advance", rig_allocs);
  if (loop.state() != LoopState::kRun) state.SkipWithError("the firmware loop left Run");
  if (mailbox.refused() != 0) state.SkipWithError("the simulated bus refused staged frames");
}

void BM_FirmwareTickPaperCase1Nonadaptive(benchmark::State& state) {
  const sim::Scenario sc = scenario("paper-case1");
  NonadaptiveController<Arm> c(sim::build_model<Arm>(sc.model),
                               sim::build_trajectory<double, 2>(sc.trajectory),
                               sim::build_tracking_gains<double, 2>(sc.controller), sc.period_s);
  run_ticks(state, sc, c);
}

void BM_FirmwareTickPaperCase2Adaptive(benchmark::State& state) {
  const sim::Scenario sc = scenario("paper-case2");
  AdaptiveController<Arm> c(sim::build_trajectory<double, 2>(sc.trajectory),
                            sim::build_tracking_gains<double, 2>(sc.controller),
                            sim::build_adaptation_gains<double, 2, Arm::kParams>(sc.controller),
                            sim::build_initial_estimates<double, 2, Arm::kParams>(sc.controller, sim::build_model<Arm>(sc.model)),
                            sc.period_s);
  run_ticks(state, sc, c);
}

void BM_LoopTickAlonePaperCase1Nonadaptive(benchmark::State& state) {
  const sim::Scenario sc = scenario("paper-case1");
  NonadaptiveController<Arm> c(sim::build_model<Arm>(sc.model),
                               sim::build_trajectory<double, 2>(sc.trajectory),
                               sim::build_tracking_gains<double, 2>(sc.controller), sc.period_s);
  run_ticks_alone(state, sc, c);
}

void BM_LoopTickAlonePaperCase2Adaptive(benchmark::State& state) {
  const sim::Scenario sc = scenario("paper-case2");
  AdaptiveController<Arm> c(sim::build_trajectory<double, 2>(sc.trajectory),
                            sim::build_tracking_gains<double, 2>(sc.controller),
                            sim::build_adaptation_gains<double, 2, Arm::kParams>(sc.controller),
                            sim::build_initial_estimates<double, 2, Arm::kParams>(sc.controller, sim::build_model<Arm>(sc.model)),
                            sc.period_s);
  run_ticks_alone(state, sc, c);
}

BENCHMARK(BM_FirmwareTickPaperCase1Nonadaptive)->UseManualTime();
BENCHMARK(BM_FirmwareTickPaperCase2Adaptive)->UseManualTime();
BENCHMARK(BM_LoopTickAlonePaperCase1Nonadaptive)->UseManualTime();
BENCHMARK(BM_LoopTickAlonePaperCase2Adaptive)->UseManualTime();

}  // namespace
}  // namespace fj::bench
