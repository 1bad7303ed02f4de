// The mapping from SocketCAN error frames (linux/can/error.h) to the HAL bus state and counters.
#include <gtest/gtest.h>
#include <linux/can/error.h>

#include "fj/hal/socketcan/error_frame_state.hpp"

namespace {

using fj::hal::BusState;
using fj::hal::CanFrame;
using fj::hal::socketcan::apply_error_frame;
using fj::hal::socketcan::ErrorFrameState;

CanFrame error_frame(std::uint32_t classes, std::uint8_t ctrl = 0, std::uint8_t tec = 0,
                     std::uint8_t rec = 0) {
  CanFrame f;
  f.flags = fj::hal::kCanFlagError;
  f.id = classes;
  f.dlc = CAN_ERR_DLC;
  f.data[1] = ctrl;
  f.data[6] = tec;
  f.data[7] = rec;
  return f;
}

TEST(SocketCanErrorFrames, PassiveReportWithCountsMakesTheBusErrorPassive) {
  ErrorFrameState s;
  apply_error_frame(error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_PASSIVE, 130, 4), s);
  EXPECT_EQ(s.state, BusState::kErrorPassive);
  EXPECT_EQ(s.tx_error_count, 130);
  EXPECT_EQ(s.rx_error_count, 4);
  EXPECT_EQ(s.error_frames, 1u);
}

TEST(SocketCanErrorFrames, RxPassiveCountsAsErrorPassiveToo) {
  ErrorFrameState s;
  apply_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE), s);
  EXPECT_EQ(s.state, BusState::kErrorPassive);
}

TEST(SocketCanErrorFrames, WarningAfterPassiveIsErrorActiveAgain) {
  ErrorFrameState s;
  apply_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE), s);
  apply_error_frame(error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_WARNING, 100, 0), s);
  EXPECT_EQ(s.state, BusState::kErrorActive);
  EXPECT_EQ(s.tx_error_count, 100);
}

TEST(SocketCanErrorFrames, BusOffThenRestartedReturnsToErrorActiveWithZeroCounters) {
  ErrorFrameState s;
  apply_error_frame(error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_PASSIVE, 200, 0), s);
  apply_error_frame(error_frame(CAN_ERR_BUSOFF), s);
  EXPECT_EQ(s.state, BusState::kBusOff);
  EXPECT_EQ(s.tx_error_count, 200);  // no CAN_ERR_CNT in the bus-off frame: last known kept
  apply_error_frame(error_frame(CAN_ERR_RESTARTED), s);
  EXPECT_EQ(s.state, BusState::kErrorActive);
  EXPECT_EQ(s.tx_error_count, 0);
  EXPECT_EQ(s.rx_error_count, 0);
  EXPECT_EQ(s.error_frames, 3u);
}

TEST(SocketCanErrorFrames, CountsWithoutTheCntFlagAreNotTrusted) {
  ErrorFrameState s;
  apply_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING, 99, 98), s);
  EXPECT_EQ(s.tx_error_count, 0);
  EXPECT_EQ(s.rx_error_count, 0);
  EXPECT_EQ(s.state, BusState::kErrorActive);
}

TEST(SocketCanErrorFrames, ControllerOverflowAndMissingAckAreCounted) {
  ErrorFrameState s;
  apply_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW), s);
  apply_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW), s);
  apply_error_frame(error_frame(CAN_ERR_ACK), s);
  EXPECT_EQ(s.controller_rx_overflows, 2u);
  EXPECT_EQ(s.no_ack_reports, 1u);
  EXPECT_EQ(s.state, BusState::kErrorActive);  // an overflow says nothing about confinement
}

TEST(SocketCanErrorFrames, DataFramesAreIgnored) {
  ErrorFrameState s;
  CanFrame data = error_frame(CAN_ERR_BUSOFF);
  data.flags = 0;
  apply_error_frame(data, s);
  EXPECT_EQ(s.state, BusState::kErrorActive);
  EXPECT_EQ(s.error_frames, 0u);
}

}  // namespace
