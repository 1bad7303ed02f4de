// The parts of the lockstep soak that run on the host without a bus: the random fault
// expansion (fault_schedule.hpp), the operator policy (operator_policy.hpp), their scenario
// keys, and the streamed trace (trace_stream.hpp) against the in-memory trace it replaces.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "fj/sim/fault_schedule.hpp"
#include "fj/sim/operator_policy.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/trace_stream.hpp"

namespace {

using fj::sim::FaultRng;
using fj::sim::RandomFaultKind;
using fj::sim::RandomFaultSpec;

RandomFaultSpec all_kinds(std::uint64_t seed) {
  RandomFaultSpec s;
  s.seed = seed;
  s.min_interval_s = 20;
  s.max_interval_s = 30;
  s.loss_burst = s.drive_reboot = s.garbage_frames = true;
  return s;
}

TEST(SoakRandomFaults, SplitMix64MatchesTheReferenceSequence) {
  // The first outputs of Vigna's splitmix64.c for seed 0 (and 1234567, from its test vectors).
  FaultRng r(0);
  EXPECT_EQ(r.next(), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(r.next(), 0x6E789E6AA1B965F4ull);
  FaultRng s(1234567);
  EXPECT_EQ(s.next(), 6457827717110365317ull);
  EXPECT_EQ(s.next(), 3203168211198807973ull);
}

TEST(SoakRandomFaults, GapsKindsJointsAndFramesStayInTheirRanges) {
  const double T = 0.001;
  const auto ev = fj::sim::random_fault_events(all_kinds(3), T, 2, 24 * 3600 * 1000LL);
  ASSERT_GT(ev.size(), 2000u);  // a day at one fault every 20-30 s: ~3456
  std::int64_t prev = 0, min_gap = 1 << 30, max_gap = 0;
  std::set<int> kinds, joints, frames;
  for (const auto& e : ev) {
    const std::int64_t gap = e.run_tick - prev;
    min_gap = std::min(min_gap, gap);
    max_gap = std::max(max_gap, gap);
    prev = e.run_tick;
    kinds.insert(static_cast<int>(e.kind));
    joints.insert(e.joint);
    frames.insert(e.frames);
  }
  EXPECT_GE(min_gap, 20000);
  EXPECT_LE(max_gap, 30000);
  EXPECT_LT(min_gap, 20100);  // the whole range is used
  EXPECT_GT(max_gap, 29900);
  EXPECT_EQ(kinds.size(), 3u);
  EXPECT_EQ(joints, (std::set<int>{0, 1}));
  EXPECT_EQ(frames, (std::set<int>{1, 2, 3, 4}));
}

TEST(SoakRandomFaults, TheSameSeedGivesTheSameListAnotherSeedAnother) {
  const auto a = fj::sim::random_fault_events(all_kinds(11), 0.001, 2, 600000);
  const auto b = fj::sim::random_fault_events(all_kinds(11), 0.001, 2, 600000);
  const auto c = fj::sim::random_fault_events(all_kinds(12), 0.001, 2, 600000);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].run_tick, b[i].run_tick);
    EXPECT_EQ(a[i].kind, b[i].kind);
    EXPECT_EQ(a[i].content_seed, b[i].content_seed);
  }
  ASSERT_FALSE(c.empty());
  EXPECT_NE(a.front().run_tick, c.front().run_tick);
}

TEST(SoakRandomFaults, OnlyTheEnabledKindsAreDrawn) {
  RandomFaultSpec s = all_kinds(5);
  s.drive_reboot = s.garbage_frames = false;
  for (const auto& e : fj::sim::random_fault_events(s, 0.001, 2, 3600000)) EXPECT_EQ(e.kind, RandomFaultKind::kLossBurst);
  s.min_interval_s = -1;
  EXPECT_TRUE(fj::sim::random_fault_events(s, 0.001, 2, 3600000).empty());
}

TEST(SoakRandomFaults, GarbageFramesCarryFeedbackIdsTheLoopDecodes) {
  fj::protocol::BusLayout<2> layout{};
  std::set<std::uint32_t> allowed;
  for (std::size_t j = 0; j < 2; ++j) {
    const std::uint32_t node = layout.drive_node_ids[j];
    allowed.insert(node << 5 | 0x01);
    allowed.insert(node << 5 | 0x09);
    allowed.insert(fj::protocol::link::state_can_id(layout.link_encoders[j].node_id));
  }
  FaultRng r(99);
  std::set<std::uint32_t> seen;
  std::set<int> dlcs;
  for (int i = 0; i < 2000; ++i) {
    const fj::hal::CanFrame f = fj::sim::garbage_frame(r, layout, fj::sim::DriveProtocol::kCanSimple);
    EXPECT_TRUE(allowed.count(f.id)) << f.id;
    EXPECT_LE(f.dlc, 8);
    EXPECT_FALSE(f.is_fd() || f.is_rtr() || f.is_extended());
    seen.insert(f.id);
    dlcs.insert(f.dlc);
  }
  EXPECT_EQ(seen, allowed);
  EXPECT_EQ(dlcs.size(), 9u);
}

// A loop as OperatorPolicy sees it: a state, and the two requests counted.
struct FakeLoop {
  fj::LoopState s = fj::LoopState::kRun;
  int resumes = 0, recoveries = 0;
  fj::LoopState state() const { return s; }
  void request_resume() { ++resumes; }
  void request_recovery() { ++recoveries; }
};

TEST(SoakOperatorPolicy, AsksAfterTheDelayThenEveryDelayWhileTheStateLasts) {
  fj::sim::OperatorSpec spec;
  spec.resume_after_s = 0.003;
  spec.recover_after_s = 0.005;
  fj::sim::OperatorPolicy p(spec, 0.001);
  FakeLoop loop;
  std::vector<int> resume_ticks, recover_ticks;
  for (fj::Tick k = 0; k < 40; ++k) {
    loop.s = k < 10 ? fj::LoopState::kRun : k < 18 ? fj::LoopState::kSafeStop : k < 20 ? fj::LoopState::kRun
                                                                           : fj::LoopState::kFault;
    const int r0 = loop.resumes, c0 = loop.recoveries;
    p.after_tick(k, loop);
    if (loop.resumes > r0) resume_ticks.push_back(static_cast<int>(k));
    if (loop.recoveries > c0) recover_ticks.push_back(static_cast<int>(k));
  }
  EXPECT_EQ(resume_ticks, (std::vector<int>{13, 16}));               // SafeStop entered on 10
  EXPECT_EQ(recover_ticks, (std::vector<int>{25, 30, 35}));          // Fault entered on 20
  EXPECT_EQ(p.resumes_requested(), 2u);
  EXPECT_EQ(p.recoveries_requested(), 3u);
}

TEST(SoakOperatorPolicy, AnEscalationToFaultRestartsTheDelayAndNoneAsksNothing) {
  fj::sim::OperatorSpec spec;
  spec.resume_after_s = 0.004;
  spec.recover_after_s = 0.004;
  fj::sim::OperatorPolicy p(spec, 0.001);
  FakeLoop loop;
  for (fj::Tick k = 0; k < 12; ++k) {
    loop.s = k < 2 ? fj::LoopState::kSafeStop : fj::LoopState::kFault;  // escalated on tick 2
    p.after_tick(k, loop);
  }
  EXPECT_EQ(loop.resumes, 0);     // SafeStop lasted 2 ticks
  EXPECT_EQ(loop.recoveries, 2);  // ticks 6 and 10
  fj::sim::OperatorPolicy none(fj::sim::OperatorSpec{}, 0.001);
  EXPECT_FALSE(none.any());
  FakeLoop idle;
  idle.s = fj::LoopState::kFault;
  for (fj::Tick k = 0; k < 100; ++k) none.after_tick(k, idle);
  EXPECT_EQ(idle.recoveries, 0);
}

// paper-case1 (host_sim/scenarios) with `extra` appended.
std::string two_link(const std::string& extra) {
  std::ifstream in(fj::sim::resolve_scenario_path("paper-case1"));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str() + extra;
}

TEST(SoakScenarioKeys, RandomFaultsAndOperatorParseAndRoundTrip) {
  const fj::sim::Scenario s = fj::sim::parse_scenario(
      two_link("faults:\n  random: {seed: 9, interval_s: [0.5, 1.5], loss_burst_s: 0.02, kinds: [garbage_frames, loss_burst],"
               " max_garbage_frames: 3}\noperator: {resume_after_s: 0.1, recover_after_s: 0.25}\n"),
      "t.yaml");
  EXPECT_EQ(s.faults.random.seed, 9u);
  EXPECT_EQ(s.faults.random.min_interval_s, 0.5);
  EXPECT_EQ(s.faults.random.max_interval_s, 1.5);
  EXPECT_EQ(s.faults.random.loss_burst_s, 0.02);
  EXPECT_TRUE(s.faults.random.garbage_frames && s.faults.random.loss_burst && !s.faults.random.drive_reboot);
  EXPECT_EQ(s.faults.random.max_garbage_frames, 3);
  EXPECT_TRUE(s.faults.any());
  EXPECT_EQ(s.operator_policy.resume_after_s, 0.1);
  EXPECT_EQ(s.operator_policy.recover_after_s, 0.25);
  const fj::sim::Scenario back = fj::sim::parse_scenario(fj::sim::to_json(s).dump(), "back.json");
  EXPECT_EQ(fj::sim::to_json(back).dump(), fj::sim::to_json(s).dump());
}

TEST(SoakScenarioKeys, BadValuesAreErrorsNamingTheKey) {
  auto error_of = [](const std::string& extra) {
    try {
      (void)fj::sim::parse_scenario(two_link(extra), "t.yaml");
    } catch (const fj::sim::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("faults:\n  random: {seed: 1, interval_s: [1, 2], kinds: [meteor]}\n").find("faults.random.kinds[0]"),
            std::string::npos);
  EXPECT_NE(error_of("faults:\n  random: {seed: 1, interval_s: [2, 1], kinds: [loss_burst]}\n").find("faults.random.interval_s"),
            std::string::npos);
  EXPECT_NE(error_of("faults:\n  random: {seed: -1, interval_s: [1, 2], kinds: [loss_burst]}\n").find("faults.random.seed"),
            std::string::npos);
  EXPECT_NE(error_of("operator: {resume_after_s: -3}\n").find("operator.resume_after_s"), std::string::npos);
  EXPECT_NE(error_of("operator: {resume_after: 1}\n").find("operator.resume_after"), std::string::npos);
}

fj::sim::TraceTable sample_table(int rows) {
  fj::sim::TraceTable t;
  t.columns = {"t", "tau_1", "tau_2", "el_1", "el_2", "x"};
  FaultRng r(4);
  auto u = [&] { return static_cast<double>(r.next() >> 11) * 0x1p-53 - 0.5; };
  for (int i = 0; i < rows; ++i) {
    // Ticks with gaps (rows only in Run), values of every magnitude, a NaN column.
    const double tk = i + (i > rows / 2 ? 37 : 0);
    for (double v : {tk * 0.001, 40 * u(), u(), 1e-7 * u(), std::ldexp(u(), -40), std::nan("")}) t.data.push_back(v);
  }
  return t;
}

TEST(SoakTraceStream, WriterWritesTheBytesOfWriteTraceCsvAndMetricsAreTheSame) {
  const auto dir = std::filesystem::temp_directory_path() / ("fj_soak_parts_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (int rows : {0, 1, 4999, 5000, 5001, 12345}) {
    const fj::sim::TraceTable t = sample_table(rows);
    fj::sim::write_trace_csv(t, (dir / "a.csv").string());
    fj::sim::TraceWriter w;
    w.open((dir / "b.csv").string(), t.columns);
    fj::sim::StreamingTrackingMetrics m(2, 0.001, fj::sim::kTrackingWindow_s, 0, 3, 1);
    for (std::size_t r = 0; r < t.rows(); ++r) {
      w.row(&t.data[r * t.columns.size()]);
      m.add(&t.data[r * t.columns.size()]);
    }
    w.close();
    auto slurp = [](const std::filesystem::path& p) {
      std::ifstream in(p);
      std::stringstream ss;
      ss << in.rdbuf();
      return ss.str();
    };
    EXPECT_EQ(slurp(dir / "a.csv"), slurp(dir / "b.csv")) << rows;
    const fj::sim::TrackingMetrics want = fj::sim::tracking_metrics(t, 2, 0.001);
    const fj::sim::TrackingMetrics got = m.result();
    EXPECT_EQ(got.rms_error_rad, want.rms_error_rad) << rows;  // bit for bit
    EXPECT_EQ(got.max_abs_error_rad, want.max_abs_error_rad) << rows;
    EXPECT_EQ(got.max_abs_torque_Nm, want.max_abs_torque_Nm) << rows;
    fj::sim::TraceReader in((dir / "b.csv").string());
    EXPECT_EQ(in.columns(), t.columns);
    std::size_t r = 0;
    for (; in.next(); ++r)
      for (std::size_t c = 0; c + 1 < t.columns.size(); ++c) EXPECT_EQ(in.row()[c], t.data[r * t.columns.size() + c]);
    EXPECT_EQ(r, t.rows());
  }
  std::ofstream(dir / "bad.csv") << "t,x\n1,2\n3\n";
  fj::sim::TraceReader bad((dir / "bad.csv").string());
  EXPECT_TRUE(bad.next());
  EXPECT_THROW(bad.next(), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(SoakTraceStream, ResidentMemoryIsReadFromProc) {
  const long kib = fj::sim::resident_memory_kib();
  EXPECT_GT(kib, 100);         // a process with a C++ runtime
  EXPECT_LT(kib, 1L << 22);    // below 4 GiB
}

}  // namespace
