#pragma once
// Reading a `candump -L` log: one frame per line, "(SECONDS.MICROS) IFACE ID#DATA", with
// ID 3 hex digits (11-bit) or 8 (29-bit; CAN_ERR_FLAG 0x20000000 marks an error frame),
// DATA 0..8 bytes in hex, "R" or "R<dlc>" for a remote frame. CAN FD lines ("ID##F...") are
// not classic frames and are skipped (counted). Host-only.
#include <cstdint>
#include <string>
#include <vector>

#include "fj/hal/can_frame.hpp"

namespace fj::sim::hil {

struct LoggedFrame {
  std::int64_t time_us = 0;  // the log's timestamp [us]
  hal::CanFrame frame{};
};

struct CandumpLog {
  std::vector<LoggedFrame> frames;  // in file order
  std::uint64_t fd_frames_skipped = 0;
};

/// Parses one line. False (and `why` set) if it is not a classic candump -L frame line.
bool parse_candump_line(const std::string& line, LoggedFrame& out, std::string& why);

/// Reads the whole file. Throws std::runtime_error("FILE:LINE: why") on a malformed line or an
/// unreadable file.
CandumpLog read_candump_log(const std::string& path);

}  // namespace fj::sim::hil
