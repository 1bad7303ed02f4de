// fj-identify --candump: a candump -L log of a CiA 402 run decoded into the identification log
// (fj/sim/identify/candump.hpp). The frames are made by the project's encoders from known
// signals: the decoded log must hold them as the hardware counts them; a malformed line is
// refused naming it, by the library and by the tool (exit 2).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>

#include "fj/protocol/cia402.hpp"
#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/sim/identify/candump.hpp"

namespace candump_test {
namespace {

namespace fs = std::filesystem;
namespace id = fj::sim::identify;
namespace co = fj::protocol::cia402;
namespace lk = fj::protocol::link;

constexpr int kJoints = 2;
constexpr int kPeriods = 300;
constexpr double kGear = 100, kRated_mNm = 500;
constexpr std::uint32_t kMotorCpr = 131072, kLinkCpr = 131072;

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

double link_rad(int j, int k) { return (j == 0 ? 3.1 : -0.5) + 0.4 * std::sin(0.01 * k + j); }  // joint 1 crosses +-pi
double motor_rad(int j, int k) { return link_rad(j, k) + 0.002 * std::cos(0.02 * k); }
std::int16_t permille(int j, int k) { return static_cast<std::int16_t>(std::lround(300 * std::sin(0.013 * k + j))); }

// Per period k at 1 ms: RPDO1s, SYNC, TPDO2s, link encoder frames (one in ten TPDO2s lost).
std::string candump() {
  const id::CandumpLayout l = id::CandumpLayout::firmware_path(kJoints, kGear, kMotorCpr, kRated_mNm, kLinkCpr);
  std::string s;
  for (int k = 0; k < kPeriods; ++k) {
    const std::int64_t t = 1700000000000000 + 1000LL * k;
    for (int j = 0; j < kJoints; ++j) s += line(t, co::encode_rpdo1(static_cast<std::uint8_t>(j + 1), {0x0F, permille(j, k)}));
    s += line(t + 10, fj::hal::CanFrame{.id = co::kCobIdSync, .dlc = 0});
    for (int j = 0; j < kJoints; ++j) {
      if (j == 1 && k % 10 == 5) continue;
      const auto counts = static_cast<std::int32_t>(std::lround(motor_rad(j, k) * kGear / (2 * std::numbers::pi) * kMotorCpr));
      s += line(t + 600, co::encode_tpdo2(static_cast<std::uint8_t>(j + 1), {counts, 0}));
    }
    for (int j = 0; j < kJoints; ++j) {
      const auto& e = l.link_encoders[static_cast<std::size_t>(j)];
      double c = link_rad(j, k) / (2 * std::numbers::pi) * kLinkCpr + e.zero_offset_counts;
      c -= kLinkCpr * std::floor(c / kLinkCpr);  // single turn
      lk::LinkEncoderState st;
      st.position_counts = static_cast<std::int32_t>(std::lround(c)) % static_cast<std::int32_t>(kLinkCpr);
      st.sequence = static_cast<std::uint8_t>(k);
      s += line(t + 700, lk::encode_link_encoder_state(e.node_id, st));
    }
  }
  return s;
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = fs::path(::testing::TempDir()) / name;
  std::ofstream(p) << text;
  return p;
}

TEST(IdentifyFromACandump, DecodesEveryPeriodAsTheEncodersAndTheDrivesCountIt) {
  const id::CandumpLayout l = id::CandumpLayout::firmware_path(kJoints, kGear, kMotorCpr, kRated_mNm, kLinkCpr);
  const id::JointLog log = id::read_candump_cia402(write("run.log", candump()).string(), l);
  ASSERT_EQ(log.samples(), kPeriods);
  EXPECT_NEAR(log.period_s(), 1e-3, 1e-9);
  const double link_step = 2 * std::numbers::pi / kLinkCpr, motor_step = 2 * std::numbers::pi / (kMotorCpr * kGear);
  double worst_link = 0, worst_motor = 0;
  for (int k = 0; k < kPeriods; ++k)
    for (int j = 0; j < kJoints; ++j) {
      // The torque applied from the SYNC: the RPDO1 just before it, in N m at the joint.
      EXPECT_DOUBLE_EQ(log.tau_Nm(k, j), permille(j, k) * kRated_mNm * 1e-6 * kGear);
      worst_link = std::max(worst_link, std::abs(log.ql_rad(k, j) - link_rad(j, k)));
      // A lost TPDO2 holds the previous period's angle.
      const int km = (j == 1 && k % 10 == 5) ? k - 1 : k;
      worst_motor = std::max(worst_motor, std::abs(log.qm_rad(k, j) - motor_rad(j, km)));
    }
  // Within half a count (plus float rounding of the conversion), across joint 1's wrap at pi.
  EXPECT_LT(worst_link, 0.5 * link_step * 1.01);
  EXPECT_LT(worst_motor, 0.5 * motor_step * 1.01);
  EXPECT_GT(log.ql_rad.col(0).maxCoeff(), std::numbers::pi);  // unwrapped
}

TEST(IdentifyFromACandump, RefusesAMalformedLineNamingIt) {
  std::string text = candump();
  const std::size_t third = text.find('\n', text.find('\n') + 1) + 1;
  text.insert(third, "(1700000000.000500) can0 2G1#00\n");
  const fs::path p = write("bad.log", text);
  const id::CandumpLayout l = id::CandumpLayout::firmware_path(kJoints, kGear, kMotorCpr, kRated_mNm, kLinkCpr);
  try {
    id::read_candump_cia402(p.string(), l);
    FAIL() << "accepted a malformed line";
  } catch (const id::LogError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3: bad id"), std::string::npos) << e.what();
  }
  const std::string cmd = std::string(FJ_IDENTIFY_BIN) + " --robot " + FJ_ROBOT_DIR + "/three_joint_arm.urdf --candump " +
                          p.string() + " --rated-torque-mNm 500 --out " + (fs::path(::testing::TempDir()) / "bad_out").string() +
                          " 2> " + (fs::path(::testing::TempDir()) / "bad_err.txt").string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream err(fs::path(::testing::TempDir()) / "bad_err.txt");
  const std::string msg((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(msg.find("line 3: bad id"), std::string::npos) << msg;
}

}  // namespace
}  // namespace candump_test
