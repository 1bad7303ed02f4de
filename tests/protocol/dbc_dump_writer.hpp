#pragma once
// The output side of the DBC dump tools (dbc_frame_dump.cpp, cia402_dbc_dump.cpp), read by
// dbc_crosscheck.py: a candump -L log of the frames and a JSONL of what each one carries.
//   <dir>/frames.log      "(0.001000) vcan0 02E#0000C03F", frame k at k ms
//   <dir>/expected.jsonl  {"id", "dlc", "message": DBC name, "signals": {name: physical value}}
// Floats are written with %.17g, exact for a float widened to double, so the reader compares
// with ==.
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fj/hal/can_frame.hpp"

namespace fj::test {

class DbcDumpWriter {
 public:
  // False (and a message) when the directory cannot be written.
  bool open(const std::string& dir) {
    dir_ = dir;
    log_ = std::fopen((dir + "/frames.log").c_str(), "w");
    expected_ = std::fopen((dir + "/expected.jsonl").c_str(), "w");
    if (log_ != nullptr && expected_ != nullptr) return true;
    std::fprintf(stderr, "cannot write into %s\n", dir.c_str());
    return false;
  }

  void add(const hal::CanFrame& f, const std::string& message, const std::string& signals_json) {
    std::fprintf(log_, "(%d.%06d) vcan0 %03" PRIX32 "#", count_ / 1000, (count_ % 1000) * 1000, f.id);
    for (int i = 0; i < f.dlc; ++i) std::fprintf(log_, "%02X", f.data[static_cast<std::size_t>(i)]);
    std::fprintf(log_, "\n");
    std::fprintf(expected_,
                 "{\"id\": %" PRIu32 ", \"dlc\": %d, \"message\": \"%s\", \"signals\": {%s}}\n",
                 f.id, f.dlc, message.c_str(), signals_json.c_str());
    ++count_;
  }

  // The C++ side's own check of a frame (it must decode back to its inputs).
  void check(bool ok, const char* what) {
    if (ok) return;
    std::fprintf(stderr, "C++ self-check failed: %s\n", what);
    ++failures_;
  }

  // Closes both files; the tool's exit status (0: every self-check passed).
  int finish() {
    std::fclose(log_);
    std::fclose(expected_);
    std::printf("wrote %d frames to %s (C++ self-check failures: %d)\n", count_, dir_.c_str(), failures_);
    return failures_ == 0 ? 0 : 1;
  }

 private:
  std::string dir_;
  std::FILE* log_ = nullptr;
  std::FILE* expected_ = nullptr;
  int count_ = 0;
  int failures_ = 0;
};

inline std::string dbc_num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
inline std::string dbc_num(std::int64_t v) { return std::to_string(v); }
inline std::string dbc_field(const char* name, const std::string& value) {
  return std::string("\"") + name + "\": " + value;
}

}  // namespace fj::test
