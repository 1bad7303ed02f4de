// The SDO client against a scripted CiA 301 server: expedited and segmented transfers both
// ways, the toggle bit, aborts from both ends, the timeout in ticks, and the abort code names.
#include "fj/protocol/canopen_sdo_client.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "canopen_scripted_server.hpp"

namespace fj::protocol::canopen {
namespace {

using testing::ScriptedSdoServer;

constexpr std::uint8_t kSdoTestNode = 4;
constexpr Tick kSdoTestTimeout = 20;

// One request/response exchange per tick until the transfer ends or `max_ticks` pass; returns
// the tick at which it ended. Every frame the client sends is recorded.
struct SdoHarness {
  SdoClient client{kSdoTestNode, kSdoTestTimeout};
  ScriptedSdoServer server{kSdoTestNode};
  std::vector<hal::CanFrame> sent;
  Tick now = 0;

  Tick run(Tick max_ticks = 200) {
    for (Tick k = 0; k < max_ticks; ++k, ++now) {
      client.poll(now);
      if (const auto req = client.take_request(now)) {
        sent.push_back(*req);
        if (const auto resp = server.handle(*req)) client.on_response(*resp, now);
      }
      if (!client.busy()) return now;
    }
    return now;
  }
};

TEST(CanopenSdoClient, ExpeditedDownloadOfEachSize) {
  SdoHarness h;
  h.server.set_u32(0x6060, 0, 0, 1);
  h.server.set_u32(0x1017, 0, 0, 2);
  h.server.set_u32(0x6076, 0, 0, 4);
  ASSERT_TRUE(h.client.start_download_value(0x6060, 0, 10, 1, h.now));
  h.run();
  EXPECT_EQ(h.client.status(), SdoStatus::kDone);
  ASSERT_EQ(h.sent.size(), 1u);
  EXPECT_EQ(h.sent[0].id, 0x604u);
  EXPECT_EQ(h.sent[0].dlc, 8);
  EXPECT_EQ(h.sent[0].data[0], 0x2F);  // ccs 1, n = 3, e, s
  EXPECT_EQ(h.sent[0].data[1], 0x60);
  EXPECT_EQ(h.sent[0].data[2], 0x60);
  EXPECT_EQ(h.sent[0].data[4], 10);
  ASSERT_TRUE(h.client.start_download_value(0x1017, 0, 100, 2, h.now));
  h.run();
  EXPECT_EQ(h.client.status(), SdoStatus::kDone);
  EXPECT_EQ(h.sent.back().data[0], 0x2B);
  ASSERT_TRUE(h.client.start_download_value(0x6076, 0, 500000, 4, h.now));
  h.run();
  EXPECT_EQ(h.client.status(), SdoStatus::kDone);
  EXPECT_EQ(h.sent.back().data[0], 0x23);
  EXPECT_EQ(h.server.get_u32(0x6060, 0), 10u);
  EXPECT_EQ(h.server.get_u32(0x1017, 0), 100u);
  EXPECT_EQ(h.server.get_u32(0x6076, 0), 500000u);
}

TEST(CanopenSdoClient, ExpeditedUpload) {
  SdoHarness h;
  h.server.set_u32(0x1018, 1, 0x000000FB, 4, false);
  h.server.set_u32(0x6061, 0, 10, 1, false);
  ASSERT_TRUE(h.client.start_upload_value(0x1018, 1, h.now));
  h.run();
  EXPECT_EQ(h.client.status(), SdoStatus::kDone);
  EXPECT_EQ(h.client.value(), 0xFBu);
  EXPECT_EQ(h.client.bytes_transferred(), 4u);
  EXPECT_EQ(h.sent.back().data[0], 0x40);
  ASSERT_TRUE(h.client.start_upload_value(0x6061, 0, h.now));
  h.run();
  EXPECT_EQ(h.client.value(), 10u);
  EXPECT_EQ(h.client.bytes_transferred(), 1u);
}

TEST(CanopenSdoClient, SegmentedDownloadAlternatesTheToggleAndEndsWithC) {
  for (const std::size_t size : {std::size_t{5}, std::size_t{14}, std::size_t{20}}) {
    SdoHarness h;
    h.server.set(0x1008, 0, {});
    std::vector<std::uint8_t> data(size);
    for (std::size_t i = 0; i < size; ++i) data[i] = static_cast<std::uint8_t>(0xA0 + i);
    ASSERT_TRUE(h.client.start_download(0x1008, 0, data.data(), data.size(), h.now));
    h.run();
    EXPECT_EQ(h.client.status(), SdoStatus::kDone) << size;
    EXPECT_EQ(h.client.bytes_transferred(), size);
    EXPECT_EQ(h.server.find(0x1008, 0)->bytes, data);
    const std::size_t segments = (size + 6) / 7;
    ASSERT_EQ(h.sent.size(), 1 + segments);
    EXPECT_EQ(h.sent[0].data[0], 0x21);  // initiate, size indicated, not expedited
    for (std::size_t k = 0; k < segments; ++k) {
      const std::uint8_t b0 = h.sent[1 + k].data[0];
      EXPECT_EQ(sdo_toggle(b0), k % 2) << k;
      EXPECT_EQ((b0 & 1u) != 0, k + 1 == segments) << k;
    }
  }
}

TEST(CanopenSdoClient, SegmentedUploadOfEveryRemainder) {
  for (const std::size_t size : {std::size_t{4}, std::size_t{7}, std::size_t{13}, std::size_t{14}}) {
    SdoHarness h;
    h.server.force_segmented = true;
    std::vector<std::uint8_t> data(size);
    for (std::size_t i = 0; i < size; ++i) data[i] = static_cast<std::uint8_t>(i * 3 + 1);
    h.server.set(0x1008, 0, data, false);
    std::array<std::uint8_t, 32> buf{};
    ASSERT_TRUE(h.client.start_upload(0x1008, 0, buf.data(), buf.size(), h.now));
    h.run();
    EXPECT_EQ(h.client.status(), SdoStatus::kDone) << size;
    ASSERT_EQ(h.client.bytes_transferred(), size);
    EXPECT_TRUE(std::equal(data.begin(), data.end(), buf.begin()));
    EXPECT_EQ(h.sent.size(), 1 + (size + 6) / 7);
    for (std::size_t k = 0; k < h.server.toggles_seen.size(); ++k) EXPECT_EQ(h.server.toggles_seen[k], k % 2);
  }
}

TEST(CanopenSdoClient, ServerAbortEndsTheTransferWithItsCodeAndName) {
  SdoHarness h;
  h.server.set_u32(0x1018, 1, 0xFB, 4, false);
  ASSERT_TRUE(h.client.start_download_value(0x1018, 1, 1, 4, h.now));
  h.run();
  EXPECT_EQ(h.client.status(), SdoStatus::kServerAbort);
  EXPECT_EQ(h.client.abort_code(), 0x06010002u);
  EXPECT_STREQ(abort_code_name(h.client.abort_code()), "attempt to write a read only object");
  ASSERT_TRUE(h.client.start_upload_value(0x2000, 0, h.now));
  h.run();
  EXPECT_EQ(h.client.status(), SdoStatus::kServerAbort);
  EXPECT_EQ(h.client.abort_code(), abort_code::kObjectDoesNotExist);
}

TEST(CanopenSdoClient, TimeoutIsCountedInTicksAndAbortsTheServer) {
  SdoHarness h;
  h.server.set_u32(0x6060, 0, 0, 1);
  h.server.silent = true;
  ASSERT_TRUE(h.client.start_download_value(0x6060, 0, 10, 1, h.now));
  const Tick sent_at = h.now;
  const Tick ended = h.run();
  EXPECT_EQ(h.client.status(), SdoStatus::kTimeout);
  EXPECT_EQ(ended - sent_at, kSdoTestTimeout);
  EXPECT_EQ(h.client.abort_code(), abort_code::kSdoProtocolTimedOut);
  // The abort went out on the tick of the timeout, after the request.
  ASSERT_EQ(h.sent.size(), 2u);
  EXPECT_FALSE(h.client.take_request(h.now).has_value());
  const std::optional<hal::CanFrame> abort_frame = h.sent[1];
  EXPECT_EQ(abort_frame->id, 0x604u);
  EXPECT_EQ(sdo_command_specifier(abort_frame->data[0]), sdo_cs::kAbort);
  EXPECT_EQ(sdo_data_u32(*abort_frame), 0x05040000u);
  EXPECT_EQ(sdo_index(*abort_frame), 0x6060);
  // One tick short of the timeout the transfer is still waiting.
  SdoClient c{kSdoTestNode, kSdoTestTimeout};
  ASSERT_TRUE(c.start_upload_value(0x1000, 0, 0));
  ASSERT_TRUE(c.take_request(0).has_value());
  c.poll(kSdoTestTimeout - 1);
  EXPECT_TRUE(c.busy());
  c.poll(kSdoTestTimeout);
  EXPECT_EQ(c.status(), SdoStatus::kTimeout);
}

TEST(CanopenSdoClient, WrongToggleAndWrongMultiplexerAreClientAborts) {
  {
    SdoHarness h;
    h.server.force_segmented = true;
    h.server.flip_toggle = true;
    h.server.set(0x1008, 0, {1, 2, 3, 4, 5, 6, 7, 8, 9}, false);
    std::array<std::uint8_t, 16> buf{};
    ASSERT_TRUE(h.client.start_upload(0x1008, 0, buf.data(), buf.size(), h.now));
    h.run();
    EXPECT_EQ(h.client.status(), SdoStatus::kClientAbort);
    EXPECT_EQ(h.client.abort_code(), abort_code::kToggleBitNotAlternated);
    EXPECT_STREQ(abort_code_name(h.client.abort_code()), "toggle bit not alternated");
    const auto a = h.client.take_request(h.now);
    ASSERT_TRUE(a.has_value());
    EXPECT_EQ(sdo_data_u32(*a), 0x05030000u);
  }
  {
    SdoHarness h;
    h.server.wrong_multiplexer = true;
    h.server.set_u32(0x6060, 0, 0, 1);
    ASSERT_TRUE(h.client.start_download_value(0x6060, 0, 10, 1, h.now));
    h.run();
    EXPECT_EQ(h.client.status(), SdoStatus::kClientAbort);
    EXPECT_EQ(h.client.abort_code(), abort_code::kCommandSpecifierInvalid);
  }
}

TEST(CanopenSdoClient, UploadLargerThanTheBufferIsOutOfMemory) {
  SdoHarness h;
  h.server.set(0x1008, 0, std::vector<std::uint8_t>(12, 0x55), false);
  ASSERT_TRUE(h.client.start_upload_value(0x1008, 0, h.now));  // 4-byte buffer
  h.run();
  EXPECT_EQ(h.client.status(), SdoStatus::kClientAbort);
  EXPECT_EQ(h.client.abort_code(), abort_code::kOutOfMemory);
}

TEST(CanopenSdoClient, IgnoresFramesWhileIdleAndRefusesASecondTransfer) {
  SdoClient c{kSdoTestNode, kSdoTestTimeout};
  EXPECT_FALSE(c.on_response(encode_sdo_download_response(kSdoTestNode, 0x6060, 0), 0));
  EXPECT_EQ(c.ignored_frames(), 1u);
  ASSERT_TRUE(c.start_upload_value(0x1000, 0, 0));
  EXPECT_FALSE(c.start_upload_value(0x1001, 0, 0));
  EXPECT_FALSE(c.start_download_value(0x6060, 0, 1, 3, 0));  // size 3 is no value size
  ASSERT_TRUE(c.take_request(0).has_value());
  hal::CanFrame short_frame = encode_sdo_download_response(kSdoTestNode, 0x1000, 0);
  short_frame.dlc = 4;
  EXPECT_FALSE(c.on_response(short_frame, 1));
  EXPECT_TRUE(c.busy());
}

TEST(CanopenAbortCodes, EveryStandardCodeHasItsOwnName) {
  std::set<std::string> names;
  std::set<std::uint32_t> codes;
  for (const AbortCodeInfo& a : kAbortCodes) {
    EXPECT_TRUE(is_standard_abort_code(a.code));
    EXPECT_STRNE(abort_code_name(a.code), "unknown abort code");
    names.insert(abort_code_name(a.code));
    codes.insert(a.code);
  }
  EXPECT_EQ(kAbortCodeCount, 31u);
  EXPECT_EQ(names.size(), kAbortCodeCount);
  EXPECT_EQ(codes.size(), kAbortCodeCount);
  EXPECT_STREQ(abort_code_name(0x05040000), "SDO protocol timed out");
  EXPECT_STREQ(abort_code_name(0x06090011), "sub-index does not exist");
  EXPECT_STREQ(abort_code_name(0x08000022),
               "data cannot be transferred or stored to the application because of the present device state");
  EXPECT_STREQ(abort_code_name(0x12345678), "unknown abort code");
  EXPECT_FALSE(is_standard_abort_code(0));
}

}  // namespace
}  // namespace fj::protocol::canopen
