// fj-identify --candump --drive-protocol cansimple: a short run of three_joint-excite-cia402's
// excitation on the firmware path with ODrive (CANSimple) drives (500 us latency, 1 % loss, the
// controller's model 30 % off), its bus written as a candump -L log with the project's CANSimple
// and link-encoder encoders: per tick, each drive's Get_Encoder_Estimates (motor rev as float32)
// and each link encoder's counts, then the loop's Set_Input_Torque per drive, 1 % of the feedback
// frames lost. fj-sim has no bus recorder, so the log is built from the run's trace, frame by
// frame as the bus carries it. The decoded log must hold the trace as the encoders count it; the
// tool must identify K and J near the truth; a malformed line exits 2 naming it.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fj/protocol/drive_conversion.hpp"
#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/protocol/odrive_cansimple.hpp"
#include "fj/sim/identify/candump.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/serial_chains.hpp"

namespace cansimple_candump_test {
namespace {

namespace fs = std::filesystem;
namespace id = fj::sim::identify;
namespace od = fj::protocol::odrive;
namespace lk = fj::protocol::link;

constexpr int kJoints = 3;
constexpr double kGear = 100;
constexpr std::uint32_t kLinkCpr = 131072;
const double kTrueK[kJoints] = {3000, 5000, 2000};
const double kTrueJ[kJoints] = {1.14, 4.75, 0.862};

std::string line(std::int64_t t_us, const fj::hal::CanFrame& f) {
  char head[64];
  std::snprintf(head, sizeof head, "(%lld.%06lld) can0 %03X#", static_cast<long long>(t_us / 1000000),
                static_cast<long long>(t_us % 1000000), static_cast<unsigned>(f.id));
  std::string s = head;
  for (int b = 0; b < f.dlc; ++b) {
    char h[3];
    std::snprintf(h, sizeof h, "%02X", f.data[static_cast<std::size_t>(b)]);
    s += h;
  }
  return s + "\n";
}

struct Dump {
  std::string text;
  std::vector<std::vector<bool>> motor_lost, link_lost;  // [row][joint]
};

// The trace's rows as the bus of a CANSimple arm carries them (a 1 Mbit/s wire's spacing).
Dump candump_of(const fj::sim::TraceTable& tr, const id::CandumpLayout& l) {
  Dump d;
  std::mt19937_64 rng(7);
  std::bernoulli_distribution lost(0.01);
  fj::protocol::DriveConversion<double> conv;
  conv.gear_ratio = kGear;
  for (std::size_t r = 0; r < tr.rows(); ++r) {
    const auto t = static_cast<std::int64_t>(1700000000000000 + std::llround(tr.at(r, tr.column("t")) * 1e6));
    d.motor_lost.emplace_back(kJoints, false);
    d.link_lost.emplace_back(kJoints, false);
    for (int j = 0; j < kJoints; ++j) {
      const std::string c = std::to_string(j + 1);
      const double qm = tr.at(r, tr.column("qm_" + c));
      const double dqm = r > 0 ? (qm - tr.at(r - 1, tr.column("qm_" + c))) * 1e3 : 0.0;
      const auto f = od::encode_encoder_estimates(l.drive_node_ids[static_cast<std::size_t>(j)],
                                                  {conv.motor_position_rev(qm), conv.motor_velocity_rev_s(dqm)});
      d.motor_lost[r][static_cast<std::size_t>(j)] = r > 0 && lost(rng);
      if (!d.motor_lost[r][static_cast<std::size_t>(j)]) d.text += line(t - 400 + 130 * j, *f);
    }
    for (int j = 0; j < kJoints; ++j) {
      const auto& e = l.link_encoders[static_cast<std::size_t>(j)];
      double c = tr.at(r, tr.column("ql_" + std::to_string(j + 1))) / (2 * std::numbers::pi) * kLinkCpr + e.zero_offset_counts;
      c -= kLinkCpr * std::floor(c / kLinkCpr);  // single turn
      lk::LinkEncoderState st;
      st.position_counts = static_cast<std::int32_t>(std::lround(c)) % static_cast<std::int32_t>(kLinkCpr);
      st.sequence = static_cast<std::uint8_t>(r);
      d.link_lost[r][static_cast<std::size_t>(j)] = r > 0 && lost(rng);
      if (!d.link_lost[r][static_cast<std::size_t>(j)]) d.text += line(t - 300 + 90 * j, lk::encode_link_encoder_state(e.node_id, st));
    }
    for (int j = 0; j < kJoints; ++j) {
      const double tau = tr.at(r, tr.column("tau_" + std::to_string(j + 1)));
      d.text += line(t + 20 + 60 * j, *od::encode_set_input_torque(l.drive_node_ids[static_cast<std::size_t>(j)],
                                                                    conv.motor_torque_Nm(tau)));
    }
  }
  return d;
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = fs::path(::testing::TempDir()) / name;
  std::ofstream(p) << text;
  return p;
}

int tool(const std::string& args, const fs::path& err) {
  const std::string cmd = std::string(FJ_IDENTIFY_BIN) + " --robot " + FJ_ROBOT_DIR + "/three_joint_arm.urdf " + args +
                          " > /dev/null 2> " + err.string();
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(IdentifyFromACanSimpleCandump, DecodesTheRunAndIdentifiesStiffnessAndMotorInertia) {
  fj::sim::enable_serial_chains();
  fj::sim::Scenario sc = fj::sim::load_scenario(fj::sim::resolve_scenario_path("three_joint-excite-cia402"));
  sc.hardware.drive_protocol = "odrive";  // CANSimple
  sc.duration_s = 4;
  const fj::sim::RunResult run = fj::sim::simulate(sc);
  ASSERT_FALSE(run.summary.value("diverged", true)) << run.summary.dump();
  const id::CandumpLayout l =
      id::CandumpLayout::firmware_path(kJoints, kGear, 0, 0, kLinkCpr, id::CandumpProtocol::kCanSimple);
  const Dump d = candump_of(run.trace, l);
  const fs::path dump = write("cansimple_run.log", d.text);

  // Every tick is one row, the values as the encoders count them; a lost position is
  // interpolated between its neighbours (held, it would be v dt off: 1.4e-3 rad here).
  const id::JointLog log = id::read_candump(dump.string(), l);
  ASSERT_EQ(static_cast<std::size_t>(log.samples()), run.trace.rows());
  EXPECT_NEAR(log.period_s(), 1e-3, 1e-12);
  const double link_step = 2 * std::numbers::pi / kLinkCpr;
  double worst_link = 0, worst_motor = 0, worst_tau = 0, worst_lost = 0;
  int lost_rows = 0;
  for (std::size_t r = 0; r < run.trace.rows(); ++r)
    for (int j = 0; j < kJoints; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const std::string c = std::to_string(j + 1);
      const auto k = static_cast<Eigen::Index>(r);
      const double em = std::abs(log.qm_rad(k, j) - run.trace.at(r, run.trace.column("qm_" + c)));
      const double el = std::abs(log.ql_rad(k, j) - run.trace.at(r, run.trace.column("ql_" + c)));
      (d.motor_lost[r][u] ? worst_lost : worst_motor) = std::max(d.motor_lost[r][u] ? worst_lost : worst_motor, em);
      (d.link_lost[r][u] ? worst_lost : worst_link) = std::max(d.link_lost[r][u] ? worst_lost : worst_link, el);
      lost_rows += d.motor_lost[r][u] + d.link_lost[r][u];
      const double tau = run.trace.at(r, run.trace.column("tau_" + c));
      worst_tau = std::max(worst_tau, std::abs(log.tau_Nm(k, j) - tau) / std::max(1.0, std::abs(tau)));
    }
  EXPECT_GT(lost_rows, 100);
  EXPECT_LT(worst_link, 0.5 * link_step * 1.01);
  EXPECT_LT(worst_motor, 1e-6);  // float32 motor rev: 2^-24 of up to 64 rev, 2.4e-7 rad at the joint
  EXPECT_LT(worst_tau, 1e-7);    // float32 motor torque
  std::printf("lost position frames %d, worst interpolated %.3g rad\n", lost_rows, worst_lost);
  EXPECT_LT(worst_lost, 1e-4);   // measured 2.4e-5 rad (a link count and the curvature)

  // The tool on the candump. Measured: K within 0.005 to 0.12 %, J within 0.013 to 0.11 % (with the
  // positions of lost frames held instead of interpolated: joint 1 K -1.1 %, J +2.1 %).
  const fs::path out = fs::path(::testing::TempDir()) / "cansimple_id";
  ASSERT_EQ(tool("--candump " + dump.string() + " --drive-protocol cansimple --torque-delay-s 0.0005 --out " + out.string(),
                 out.string() + ".err"),
            0);
  nlohmann::json j;
  std::ifstream(out / "model.json") >> j;
  for (int i = 0; i < kJoints; ++i) {
    SCOPED_TRACE("joint " + std::to_string(i + 1));
    const auto u = static_cast<std::size_t>(i);
    ASSERT_TRUE(j.at("stiffness_Nm_per_rad").at(u).is_number()) << j.at("stiffness_Nm_per_rad_not_identified").dump();
    ASSERT_TRUE(j.at("motor_inertia_kgm2").at(u).is_number()) << j.at("motor_inertia_kgm2_not_identified").dump();
    const double K = j["stiffness_Nm_per_rad"][u].get<double>(), J = j["motor_inertia_kgm2"][u].get<double>();
    std::printf("joint %d: K %.6g (%+.3f %%), J %.6g (%+.3f %%)\n", i + 1, K, 100 * (K / kTrueK[i] - 1), J,
                100 * (J / kTrueJ[i] - 1));
    EXPECT_NEAR(K / kTrueK[i], 1.0, 0.005);
    EXPECT_NEAR(J / kTrueJ[i], 1.0, 0.005);
  }
}

TEST(IdentifyFromACanSimpleCandump, RefusesARejectedFrameAndALostTickNamingTheLine) {
  const id::CandumpLayout l =
      id::CandumpLayout::firmware_path(kJoints, kGear, 0, 0, kLinkCpr, id::CandumpProtocol::kCanSimple);
  // 300 ticks of a still arm at 1 kHz.
  std::string good;
  for (int k = 0; k < 300; ++k) {
    const std::int64_t t = 1700000000000000 + 1000LL * k;
    for (int j = 0; j < kJoints; ++j) {
      good += line(t, *od::encode_encoder_estimates(static_cast<std::uint8_t>(j), {0.5f * float(j), 0.0f}));
      lk::LinkEncoderState st;
      st.position_counts = static_cast<std::int32_t>(kLinkCpr / 2);
      good += line(t + 10, lk::encode_link_encoder_state(l.link_encoders[static_cast<std::size_t>(j)].node_id, st));
    }
    for (int j = 0; j < kJoints; ++j) good += line(t + 100, *od::encode_set_input_torque(static_cast<std::uint8_t>(j), 0.1f));
  }
  EXPECT_EQ(id::read_candump(write("still.log", good).string(), l).samples(), 300);

  // A Set_Input_Torque of node 1 carrying a NaN, as line 5.
  std::string bad = good;
  std::size_t at = 0;
  for (int i = 0; i < 4; ++i) at = bad.find('\n', at) + 1;
  bad.insert(at, "(1700000000.000050) can0 02E#0000C07F\n");
  const fs::path p = write("nan_torque.log", bad);
  try {
    id::read_candump(p.string(), l);
    FAIL() << "accepted a NaN torque";
  } catch (const id::LogError& e) {
    EXPECT_NE(std::string(e.what()).find("line 5: Set_Input_Torque of node 1 rejected"), std::string::npos) << e.what();
  }
  const fs::path err = fs::path(::testing::TempDir()) / "nan_torque.err";
  EXPECT_EQ(tool("--candump " + p.string() + " --drive-protocol cansimple --out " +
                     (fs::path(::testing::TempDir()) / "nan_out").string(),
                 err),
            2);
  std::ifstream e(err);
  const std::string msg((std::istreambuf_iterator<char>(e)), std::istreambuf_iterator<char>());
  EXPECT_NE(msg.find("line 5: Set_Input_Torque of node 1 rejected"), std::string::npos) << msg;

  // Tick 150's three commands lost: not a fixed rate, refused at the next tick's first command.
  std::string gap;
  std::size_t from = 0;
  for (int n = 1; from < good.size(); ++n) {
    const std::size_t to = good.find('\n', from) + 1;
    const int tick = (n - 1) / 9, in_tick = (n - 1) % 9;
    if (!(tick == 150 && in_tick >= 6)) gap += good.substr(from, to - from);
    from = to;
  }
  try {
    id::read_candump(write("gap.log", gap).string(), l);
    FAIL() << "accepted a lost tick";
  } catch (const id::LogError& ex) {
    // Tick 151's first command is line 151 * 9 + 7 of the full log, 3 lines earlier here.
    EXPECT_NE(std::string(ex.what()).find("line " + std::to_string(151 * 9 + 7 - 3) + ": tick"), std::string::npos)
        << ex.what();
  }
}

}  // namespace
}  // namespace cansimple_candump_test
