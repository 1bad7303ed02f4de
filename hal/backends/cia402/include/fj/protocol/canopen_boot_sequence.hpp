#pragma once
// The boot of one CANopen drive by its master, from a BootTable (canopen_boot_table.hpp):
//   1. NMT reset communication to the node;
//   2. wait for its boot-up message (0x700 + node, data 0x00), at most bootup_timeout_ticks;
//   3. read 0x1018 sub 1, 2, 3 and compare with table.identity (a zero field is not compared);
//   4. for each table entry in order: write it (expedited SDO download), read it back (upload)
//      and compare (for a TPDO COB-ID, 0x1800-0x19FF sub 1, bit 30 "no RTR" is not compared:
//      drives may force it);
//   5. NMT start to the node.
// One frame out per step() (an NMT command or one SDO request), so N drives on a bus boot
// concurrently with at most N frames a tick; every SDO request waits at most sdo_timeout_ticks
// (the loop's ticks) for its answer. A failure latches a BootFault naming the node, the object
// (index:sub) and why: the server's abort code (by its name), "timeout" (after
// BootTimeouts::retries further attempts), "identity mismatch" or "read-back mismatch"; only
// start() leaves it.
// A boot-up message while configuring or after the start (the drive rebooted: its dictionary is
// back at its defaults) restarts the sequence at step 3: the drive is configured again before
// it is started again (counted in restarts()).
// No heap, no exceptions; each call does a bounded amount of work.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "fj/hal/can_frame.hpp"
#include "fj/hal/tick.hpp"
#include "fj/protocol/canopen_abort_codes.hpp"
#include "fj/protocol/canopen_boot_table.hpp"
#include "fj/protocol/canopen_sdo.hpp"
#include "fj/protocol/canopen_sdo_client.hpp"

namespace fj::protocol::canopen {

struct BootTimeouts {
  Tick sdo_timeout_ticks = 100;      // an SDO request unanswered this long: a timeout
  Tick bootup_timeout_ticks = 2000;  // NMT reset communication -> boot-up message
  // A timed-out transfer (after its abort 0x05040000) or a missing boot-up message is tried
  // again this many times before the fault "timeout": a frame lost on the wire is not a
  // broken drive. Safe for the table's expedited writes and reads, which are idempotent.
  std::uint8_t retries = 2;
};

enum class BootPhase : std::uint8_t {
  kOff,                 // not started
  kResetCommunication,  // NMT reset communication due
  kWaitBootUp,
  kReadIdentity,
  kConfigure,           // writing and reading back the table
  kStartNode,           // NMT start due
  kDone,                // started
  kFault,               // latched: fault()
};

constexpr const char* describe(BootPhase p) {
  switch (p) {
    case BootPhase::kOff: return "off";
    case BootPhase::kResetCommunication: return "reset communication";
    case BootPhase::kWaitBootUp: return "wait for boot-up";
    case BootPhase::kReadIdentity: return "read identity";
    case BootPhase::kConfigure: return "configure";
    case BootPhase::kStartNode: return "start node";
    case BootPhase::kDone: return "done";
    case BootPhase::kFault: return "fault";
  }
  return "unknown";
}

enum class BootFaultKind : std::uint8_t {
  kNone,
  kAbort,             // the drive aborted an SDO transfer: abort_code
  kProtocol,          // the drive's answer broke the SDO protocol; this master aborted: abort_code
  kTimeout,           // an SDO request unanswered (abort 0x05040000 sent)
  kBootUpTimeout,     // no boot-up message after NMT reset communication
  kIdentityMismatch,  // 0x1018 sub `subindex` read `actual`, the table says `expected`
  kReadBackMismatch,  // the object read back `actual` after `expected` was written
  kInvalidTable,      // the table failed validate() (or names another node)
};

struct BootFault {
  BootFaultKind kind = BootFaultKind::kNone;
  std::uint8_t node = 0;
  std::uint16_t index = 0;  // 0 when no object is concerned (boot-up timeout, invalid table)
  std::uint8_t subindex = 0;
  std::uint32_t abort_code = 0;
  std::uint32_t expected = 0;
  std::uint32_t actual = 0;
  Tick at = 0;
  constexpr bool active() const { return kind != BootFaultKind::kNone; }
  friend constexpr bool operator==(const BootFault&, const BootFault&) = default;
};

// Why, in words: the abort code's name for kAbort / kProtocol, else the kind.
constexpr const char* describe(const BootFault& f) {
  switch (f.kind) {
    case BootFaultKind::kNone: return "none";
    case BootFaultKind::kAbort:
    case BootFaultKind::kProtocol: return abort_code_name(f.abort_code);
    case BootFaultKind::kTimeout: return "timeout";
    case BootFaultKind::kBootUpTimeout: return "timeout (no boot-up message)";
    case BootFaultKind::kIdentityMismatch: return "identity mismatch";
    case BootFaultKind::kReadBackMismatch: return "read-back mismatch";
    case BootFaultKind::kInvalidTable: return "invalid boot table";
  }
  return "unknown";
}

// "node 3, 0x1018:02: identity mismatch (expected 0x00000402, read 0x00000403)",
// "node 3, 0x6060:00: attempt to write a read only object (abort 0x06010002)",
// "node 3, 0x6076:00: timeout", "node 3: timeout (no boot-up message)". NUL-terminated; no heap.
inline constexpr std::size_t kBootFaultTextSize = 160;
constexpr std::array<char, kBootFaultTextSize> format_boot_fault(const BootFault& f) {
  std::array<char, kBootFaultTextSize> out{};
  std::size_t n = 0;
  const auto put = [&](char c) {
    if (n + 1 < out.size()) out[n++] = c;
  };
  const auto puts = [&](const char* s) {
    while (*s != '\0') put(*s++);
  };
  const auto put_dec = [&](unsigned v) {
    char d[4] = {};
    int k = 0;
    do {
      d[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0 && k < 4);
    while (k > 0) put(d[--k]);
  };
  const auto put_hex = [&](std::uint32_t v, int digits) {
    puts("0x");
    for (int i = digits - 1; i >= 0; --i) put("0123456789ABCDEF"[(v >> (4 * i)) & 0xFu]);
  };
  puts("node ");
  put_dec(f.node);
  if (f.index != 0) {
    puts(", ");
    put_hex(f.index, 4);
    put(':');
    put("0123456789ABCDEF"[f.subindex >> 4]);
    put("0123456789ABCDEF"[f.subindex & 0xFu]);
  }
  puts(": ");
  puts(describe(f));
  if (f.kind == BootFaultKind::kAbort || f.kind == BootFaultKind::kProtocol) {
    puts(" (abort ");
    put_hex(f.abort_code, 8);
    put(')');
  } else if (f.kind == BootFaultKind::kIdentityMismatch || f.kind == BootFaultKind::kReadBackMismatch) {
    puts(" (expected ");
    put_hex(f.expected, 8);
    puts(", read ");
    put_hex(f.actual, 8);
    put(')');
  }
  out[n] = '\0';
  return out;
}

template <std::size_t MaxWrites>
class DriveBootSequence {
 public:
  constexpr DriveBootSequence() = default;
  constexpr DriveBootSequence(const BootTable<MaxWrites>& table, const BootTimeouts& timeouts)
      : table_(table), timeouts_(timeouts), client_(table.node_id, timeouts.sdo_timeout_ticks) {}

  constexpr std::uint8_t node() const { return table_.node_id; }

  // Starts (or restarts, clearing a fault) from NMT reset communication.
  constexpr void start(Tick now) {
    client_.drop();
    fault_ = {};
    attempts_ = 0;
    retry_due_ = false;
    started_at_ = now;
    phase_ = BootPhase::kResetCommunication;
    if (!table_.validate().ok()) latch({BootFaultKind::kInvalidTable, table_.node_id, 0, 0, 0, 0, 0, now});
  }

  // The node's boot-up message (its heartbeat with state 0x00) was received at `now`.
  constexpr void on_bootup(Tick now) {
    switch (phase_) {
      case BootPhase::kWaitBootUp:
        begin_identity(now);
        break;
      case BootPhase::kReadIdentity:
      case BootPhase::kConfigure:
      case BootPhase::kStartNode:
      case BootPhase::kDone:
        // Rebooted (or a boot-up queued before our reset arrived late): what was written is
        // gone. Configure again before starting it. boot_ticks() counts from start() unless
        // the drive had been started (a reboot in operation: from this boot-up).
        ++restarts_;
        if (phase_ == BootPhase::kDone) started_at_ = now;
        client_.drop();
        begin_identity(now);
        break;
      case BootPhase::kOff:
      case BootPhase::kResetCommunication:  // before our reset: a power-on boot-up, not ours
      case BootPhase::kFault:
        break;
    }
  }

  // An SDO frame from the node (0x580 + node).
  constexpr void on_sdo(const hal::CanFrame& f, Tick now) { (void)client_.on_response(f, now); }

  // Advances at `now`; returns the one frame to send now, if any.
  constexpr std::optional<hal::CanFrame> step(Tick now) {
    switch (phase_) {
      case BootPhase::kOff:
      case BootPhase::kDone:
        return std::nullopt;
      case BootPhase::kResetCommunication:
        phase_ = BootPhase::kWaitBootUp;
        waiting_since_ = now;
        attempts_ = 0;
        return nmt(0x82);
      case BootPhase::kWaitBootUp:
        if (ticks_since(now, waiting_since_) >= timeouts_.bootup_timeout_ticks) {
          if (attempts_ < timeouts_.retries) {
            ++attempts_;
            ++retries_;
            waiting_since_ = now;
            return nmt(0x82);  // the reset or the boot-up message was lost: reset again
          }
          latch({BootFaultKind::kBootUpTimeout, table_.node_id, 0, 0, 0, 0, 0, now});
        }
        return std::nullopt;
      case BootPhase::kReadIdentity:
      case BootPhase::kConfigure:
        client_.poll(now);
        if (!client_.busy()) advance(now);
        if (phase_ != BootPhase::kStartNode) return client_.take_request(now);
        [[fallthrough]];  // the last read-back matched: start the node on this tick
      case BootPhase::kStartNode:
        phase_ = BootPhase::kDone;
        done_at_ = now;
        return nmt(0x01);
      case BootPhase::kFault:
        return client_.take_request(now);  // an abort owed to the server
    }
    return std::nullopt;
  }

  constexpr BootPhase phase() const { return phase_; }
  constexpr bool done() const { return phase_ == BootPhase::kDone; }
  constexpr bool faulted() const { return phase_ == BootPhase::kFault; }
  constexpr const BootFault& fault() const { return fault_; }
  // Ticks from start() (or from the boot-up of a drive that rebooted after its start) to the
  // NMT start; 0 until done.
  constexpr Tick boot_ticks() const { return done() ? done_at_ - started_at_ : 0; }
  constexpr std::uint32_t restarts() const { return restarts_; }
  // SDO transfers and NMT resets tried again after a timeout, over every boot.
  constexpr std::uint32_t retries() const { return retries_; }
  constexpr const SdoClient& sdo() const { return client_; }
  constexpr const BootTable<MaxWrites>& table() const { return table_; }

 private:
  constexpr hal::CanFrame nmt(std::uint8_t command) const {
    hal::CanFrame f;
    f.id = 0x000;
    f.dlc = 2;
    f.data[0] = command;
    f.data[1] = table_.node_id;
    return f;
  }

  constexpr void latch(const BootFault& f) {
    fault_ = f;
    phase_ = BootPhase::kFault;
  }

  constexpr void begin_identity(Tick now) {
    attempts_ = 0;
    retry_due_ = false;
    phase_ = BootPhase::kReadIdentity;
    identity_sub_ = 1;
    (void)client_.start_upload_value(kIndexIdentity, identity_sub_, now);
  }

  static constexpr std::uint32_t expected_identity(const DriveIdentity& id, std::uint8_t sub) {
    return sub == 1 ? id.vendor_id : (sub == 2 ? id.product_code : id.revision);
  }
  static constexpr std::uint32_t readback_mask(const SdoWriteEntry& e) {
    const std::uint32_t size_mask = e.size_bytes >= 4 ? 0xFFFF'FFFFu : (1u << (8u * e.size_bytes)) - 1u;
    const bool tpdo_cob_id = e.index >= 0x1800 && e.index <= 0x19FF && e.subindex == kPdoSubCobId;
    return tpdo_cob_id ? size_mask & ~0x4000'0000u : size_mask;
  }

  // The transfer in progress has ended: check it, then start the next one.
  constexpr void advance(Tick now) {
    if (retry_due_) {  // the abort of the timed-out attempt went out last tick
      retry_due_ = false;
      client_.reset();
      start_current(now);
      return;
    }
    const SdoStatus st = client_.status();
    if (st == SdoStatus::kIdle) return;
    const std::uint16_t index = client_.index();
    const std::uint8_t sub = client_.subindex();
    if (st == SdoStatus::kTimeout && attempts_ < timeouts_.retries) {
      ++attempts_;
      ++retries_;
      retry_due_ = true;  // this tick sends the abort 0x05040000, the next one the request
      return;
    }
    if (st == SdoStatus::kDone) attempts_ = 0;
    if (st != SdoStatus::kDone) {
      const BootFaultKind kind = st == SdoStatus::kServerAbort ? BootFaultKind::kAbort
                                 : st == SdoStatus::kTimeout   ? BootFaultKind::kTimeout
                                                               : BootFaultKind::kProtocol;
      latch({kind, table_.node_id, index, sub, client_.abort_code(), 0, 0, now});
      return;
    }
    if (phase_ == BootPhase::kReadIdentity) {
      const std::uint32_t want = expected_identity(table_.identity, identity_sub_);
      if (want != 0 && client_.value() != want) {
        latch({BootFaultKind::kIdentityMismatch, table_.node_id, kIndexIdentity, identity_sub_, 0, want,
               client_.value(), now});
        return;
      }
      client_.reset();
      if (identity_sub_ < 3) {
        ++identity_sub_;
        (void)client_.start_upload_value(kIndexIdentity, identity_sub_, now);
        return;
      }
      phase_ = BootPhase::kConfigure;
      entry_ = 0;
      reading_back_ = false;
      next_entry(now);
      return;
    }
    // kConfigure
    const SdoWriteEntry& e = table_.writes[entry_];
    client_.reset();
    if (!reading_back_) {
      reading_back_ = true;
      (void)client_.start_upload_value(e.index, e.subindex, now);
      return;
    }
    const std::uint32_t mask = readback_mask(e);
    if ((client_.value() & mask) != (e.value & mask)) {
      latch({BootFaultKind::kReadBackMismatch, table_.node_id, e.index, e.subindex, 0, e.value,
             client_.value(), now});
      return;
    }
    ++entry_;
    reading_back_ = false;
    next_entry(now);
  }

  // (Re)starts the transfer the phase is at: an identity read, an entry's write or read-back.
  constexpr void start_current(Tick now) {
    if (phase_ == BootPhase::kReadIdentity) {
      (void)client_.start_upload_value(kIndexIdentity, identity_sub_, now);
      return;
    }
    const SdoWriteEntry& e = table_.writes[entry_];
    if (reading_back_) (void)client_.start_upload_value(e.index, e.subindex, now);
    else (void)client_.start_download_value(e.index, e.subindex, e.value, e.size_bytes, now);
  }

  constexpr void next_entry(Tick now) {
    if (entry_ >= table_.n_writes) {
      phase_ = BootPhase::kStartNode;
      return;
    }
    const SdoWriteEntry& e = table_.writes[entry_];
    (void)client_.start_download_value(e.index, e.subindex, e.value, e.size_bytes, now);
  }

  BootTable<MaxWrites> table_{1, {0, 0, 0}, {}, 0};
  BootTimeouts timeouts_{};
  SdoClient client_{};
  BootPhase phase_ = BootPhase::kOff;
  BootFault fault_{};
  Tick started_at_ = 0;
  Tick done_at_ = 0;
  Tick waiting_since_ = 0;
  std::uint8_t identity_sub_ = 1;
  std::size_t entry_ = 0;
  bool reading_back_ = false;
  std::uint32_t restarts_ = 0;
  std::uint32_t retries_ = 0;
  std::uint8_t attempts_ = 0;  // retries of the current transfer (or of the reset)
  bool retry_due_ = false;
};

}  // namespace fj::protocol::canopen
