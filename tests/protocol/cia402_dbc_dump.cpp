// Writes CANopen / CiA 402 frames produced by the C++ encoders of fj/protocol/cia402.hpp, for an
// independent reader of docs/can/cia402.dbc (tests/protocol/dbc_crosscheck.py --dbc ...):
//   <dir>/frames.log      candump -L format: "(0.001000) vcan0 181#3702F401"
//   <dir>/expected.jsonl  one line per frame: the DBC message name and every signal's physical
//                         value in DBC units (per mille of rated torque, counts, counts/s, raw
//                         integers)
// Nodes 1 and 2 (Drive1, Drive2), NMT, the counter-less SYNC and the SDO frames of a boot
// (fj/protocol/canopen_sdo.hpp). Before writing, each frame's id
// must classify as its function and node, and the frame must decode back through the C++
// decoder to its inputs; exit status 1 otherwise. Every value is an integer, written exactly.
#include <array>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>

#include "dbc_dump_writer.hpp"

#include "fj/protocol/canopen_sdo.hpp"
#include "fj/protocol/cia402.hpp"

namespace {

using namespace fj::protocol::cia402;
using fj::hal::CanFrame;
using fj::protocol::Decoded;

constexpr std::array<std::uint8_t, 2> kNodes{1, 2};

constexpr std::int32_t kI32Min = std::numeric_limits<std::int32_t>::min();
constexpr std::int32_t kI32Max = std::numeric_limits<std::int32_t>::max();
constexpr std::int16_t kI16Min = std::numeric_limits<std::int16_t>::min();

using Writer = fj::test::DbcDumpWriter;
using fj::test::dbc_field;
using fj::test::dbc_num;
std::string field(const char* name, std::int64_t value) {
  return dbc_field(name, dbc_num(value));
}

template <class T>
bool decodes_to(const Decoded<T>& d, const T& want) {
  return d.ok() && d.get() != nullptr && *d.get() == want;
}

// The id of a node-addressed frame names its function and node, and nothing else.
bool addressed(const CanFrame& f, Function fn, std::uint8_t node) {
  return classify(f.id) == CobId{fn, node} && f.flags == 0;
}

std::string drive(std::uint8_t node) {
  return "Drive" + std::to_string(node);
}

void nmt(Writer& w) {
  constexpr NmtCommand kCommands[] = {NmtCommand::kStart, NmtCommand::kStop,
                                      NmtCommand::kEnterPreOperational, NmtCommand::kResetNode,
                                      NmtCommand::kResetCommunication};
  constexpr std::uint8_t kTargets[] = {0, 1, 2, kMaxNodeId};
  for (const NmtCommand c : kCommands)
    for (const std::uint8_t node : kTargets) {
      const CanFrame f = encode_nmt(c, node);
      w.check(classify(f.id) == CobId{Function::kNmt, 0} && f.dlc == kNmtDlc, "nmt id/dlc");
      w.check(decodes_to(decode_nmt(f), Nmt{c, node}), "nmt decode");
      w.add(f, "NMT",
            field("Command", std::int64_t{static_cast<std::uint8_t>(c)}) + ", " +
                field("Node_Id", std::int64_t{node}));
    }
}

void sync_frames(Writer& w) {
  // The bus uses the default, counter-less SYNC (DLC 0); sent twice, as on consecutive ticks.
  for (int i = 0; i < 2; ++i) {
    const auto f = encode_sync();
    w.check(f.has_value(), "sync encode");
    if (!f) continue;
    w.check(classify(f->id) == CobId{Function::kSync, 0} && f->dlc == kSyncDlc, "sync id/dlc");
    w.check(decodes_to(decode_sync(*f), Sync{}), "sync decode");
    w.add(*f, "SYNC", "");
  }
}

void emcy(Writer& w) {
  const Emcy cases[] = {
      {0x0000, 0x00, {0, 0, 0, 0, 0}},                 // error reset / no error
      {0x2310, 0x03, {0x01, 0x02, 0x03, 0x04, 0x05}},  // continuous over-current
      {0x8130, 0x11, {0x00, 0x80, 0x7F, 0x01, 0xFE}},  // heartbeat / life guard error
      {0x7305, 0x81, {0xA5, 0x5A, 0x00, 0xFF, 0x10}},  // incremental sensor 1 fault
      {0xFFFF, 0xFF, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF}},
  };
  for (const std::uint8_t node : kNodes)
    for (const Emcy& e : cases) {
      const CanFrame f = encode_emcy(node, e);
      w.check(addressed(f, Function::kEmcy, node) && f.dlc == kEmcyDlc, "emcy id/dlc");
      const auto d = decode_emcy(f);
      w.check(decodes_to(d, e), "emcy decode");
      w.check(d.ok() && d.get()->is_error_reset() == (e.error_code == 0), "emcy error reset");
      w.add(f, drive(node) + "_EMCY",
            field("Error_Code", std::int64_t{e.error_code}) + ", " +
                field("Error_Register", std::int64_t{e.error_register}) + ", " +
                field("Manufacturer_0", std::int64_t{e.manufacturer[0]}) + ", " +
                field("Manufacturer_1", std::int64_t{e.manufacturer[1]}) + ", " +
                field("Manufacturer_2", std::int64_t{e.manufacturer[2]}) + ", " +
                field("Manufacturer_3", std::int64_t{e.manufacturer[3]}) + ", " +
                field("Manufacturer_4", std::int64_t{e.manufacturer[4]}));
    }
}

constexpr std::int16_t kTorques[] = {0, 1, -1, 500, -1000, kMaxTorquePermille,
                                     -kMaxTorquePermille, kI16Min};

void tpdo1(Writer& w) {
  // 0x0237: operation enabled with voltage enabled (bit 4) and remote (bit 9), as a drive sends.
  constexpr std::uint16_t kStatuswords[] = {
      0x0000, 0xFFFF, static_cast<std::uint16_t>(statusword_of(State::kOperationEnabled) | 0x0210),
      statusword_of(State::kSwitchOnDisabled), statusword_of(State::kFault)};
  for (const std::uint8_t node : kNodes)
    for (const std::uint16_t sw : kStatuswords)
      for (const std::int16_t t : kTorques) {
        const TxPdo1 p{sw, t};
        const CanFrame f = encode_tpdo1(node, p);
        w.check(addressed(f, Function::kTpdo1, node) && f.dlc == kTxPdo1Dlc, "tpdo1 id/dlc");
        w.check(decodes_to(decode_tpdo1(f), p), "tpdo1 decode");
        w.add(f, drive(node) + "_TPDO1",
              field("Statusword", std::int64_t{p.statusword}) + ", " +
                  field("Torque_Actual", std::int64_t{p.torque_actual_permille}));
      }
}

void rpdo1(Writer& w) {
  constexpr std::uint16_t kControlwords[] = {
      kControlwordDisableVoltage, kControlwordShutdown, kControlwordSwitchOn,
      kControlwordEnableOperation, kControlwordQuickStop, kControlwordFaultReset, 0xFFFF};
  for (const std::uint8_t node : kNodes) {
    for (const std::uint16_t cw : kControlwords)
      for (const std::int16_t t : kTorques) {
        const RxPdo1 p{cw, t};
        const CanFrame f = encode_rpdo1(node, p);
        w.check(addressed(f, Function::kRpdo1, node) && f.dlc == kRxPdo1Dlc, "rpdo1 id/dlc");
        w.check(decodes_to(decode_rpdo1(f), p), "rpdo1 decode");
        w.add(f, drive(node) + "_RPDO1",
              field("Controlword", std::int64_t{p.controlword}) + ", " +
                  field("Target_Torque", std::int64_t{p.target_torque_permille}));
      }
    // Torques as the host makes them: rated 1.5 N m, rounding and symmetric saturation.
    constexpr TorqueScale kScale{1500};
    constexpr struct {
      float nm;
      std::int16_t permille;
    } kScaled[] = {{0.75f, 500}, {-1.5f, -1000}, {1.0e3f, 32767}, {-1.0e3f, -32767}};
    for (const auto& s : kScaled) {
      const auto t = kScale.to_permille(s.nm);
      w.check(t.has_value() && *t == s.permille, "torque scale");
      if (!t) continue;
      const RxPdo1 p{kControlwordEnableOperation, *t};
      const CanFrame f = encode_rpdo1(node, p);
      w.check(decodes_to(decode_rpdo1(f), p), "rpdo1 decode (scaled)");
      w.add(f, drive(node) + "_RPDO1",
            field("Controlword", std::int64_t{p.controlword}) + ", " +
                field("Target_Torque", std::int64_t{p.target_torque_permille}));
    }
  }
}

void tpdo2(Writer& w) {
  constexpr std::int32_t kPositions[] = {0, 1, -1, 1 << 17, -123456789, kI32Min, kI32Max};
  constexpr std::int32_t kVelocities[] = {0, -1, 65536, -2000000, kI32Min, kI32Max};
  for (const std::uint8_t node : kNodes)
    for (const std::int32_t pos : kPositions)
      for (const std::int32_t vel : kVelocities) {
        const TxPdo2 p{pos, vel};
        const CanFrame f = encode_tpdo2(node, p);
        w.check(addressed(f, Function::kTpdo2, node) && f.dlc == kTxPdo2Dlc, "tpdo2 id/dlc");
        w.check(decodes_to(decode_tpdo2(f), p), "tpdo2 decode");
        w.add(f, drive(node) + "_TPDO2",
              field("Position_Actual", std::int64_t{p.position_counts}) + ", " +
                  field("Velocity_Actual", std::int64_t{p.velocity_counts_s}));
      }
}

void heartbeats(Writer& w) {
  constexpr NmtState kStates[] = {NmtState::kBootUp, NmtState::kStopped, NmtState::kOperational,
                                  NmtState::kPreOperational};
  for (const std::uint8_t node : kNodes)
    for (const NmtState s : kStates) {
      const CanFrame f = encode_heartbeat(node, s);
      w.check(addressed(f, Function::kHeartbeat, node) && f.dlc == kHeartbeatDlc,
              "heartbeat id/dlc");
      w.check(decodes_to(decode_heartbeat(f), s), "heartbeat decode");
      w.add(f, drive(node) + "_Heartbeat",
            field("NMT_State", std::int64_t{static_cast<std::uint8_t>(s)}));
    }
}

// The SDO frames a boot exchanges (expedited writes and reads, a segmented read's initiate, an
// abort), in the DBC's layout: byte 0 the command specifier, the index, the subindex, 4 bytes.
void sdo(Writer& w) {
  namespace co = fj::protocol::canopen;
  const auto sdo_fields = [](const CanFrame& f) {
    return field("Command", std::int64_t{f.data[0]}) + ", " + field("Index", std::int64_t{co::sdo_index(f)}) +
           ", " + field("Subindex", std::int64_t{co::sdo_subindex(f)}) + ", " +
           field("Data", std::int64_t{co::sdo_data_u32(f)});
  };
  constexpr std::uint8_t kMode[] = {10};
  constexpr std::uint8_t kCobId[] = {0x81, 0x01, 0x00, 0x80};  // 0x80000181: RPDO1 disabled
  constexpr std::uint8_t kVendor[] = {0x78, 0x56, 0x34, 0x12};
  for (const std::uint8_t node : kNodes) {
    const CanFrame requests[] = {
        co::encode_sdo_download_expedited(node, 0x6060, 0, kMode, 1),
        co::encode_sdo_download_expedited(node, 0x1400, 1, kCobId, 4),
        co::encode_sdo_upload_initiate(node, 0x1018, 1),
        co::encode_sdo_abort(node, 0x1018, 2, 0x05040000, true),
    };
    for (const CanFrame& f : requests) {
      w.check(f.id == co::cob_id_sdo_rx(node) && f.dlc == co::kSdoDlc && f.flags == 0, "sdo request id/dlc");
      w.add(f, drive(node) + "_SDO_Request", sdo_fields(f));
    }
    const CanFrame responses[] = {
        co::encode_sdo_download_response(node, 0x6060, 0),
        co::encode_sdo_upload_expedited_response(node, 0x1018, 1, kVendor, 4),
        co::encode_sdo_upload_initiate_response(node, 0x1008, 0, 27),
        co::encode_sdo_abort(node, 0x6076, 0, 0x06010002, false),
    };
    for (const CanFrame& f : responses) {
      w.check(f.id == co::cob_id_sdo_tx(node) && f.dlc == co::kSdoDlc && f.flags == 0, "sdo response id/dlc");
      w.add(f, drive(node) + "_SDO_Response", sdo_fields(f));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <output-dir>\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  Writer w;
  if (!w.open(dir)) return 2;
  nmt(w);
  sync_frames(w);
  emcy(w);
  tpdo1(w);
  rpdo1(w);
  tpdo2(w);
  heartbeats(w);
  sdo(w);
  return w.finish();
}
