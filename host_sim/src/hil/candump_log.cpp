#include "fj/sim/hil/candump_log.hpp"

#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace fj::sim::hil {
namespace {

bool hex_value(const std::string& s, std::uint32_t& v) {
  if (s.empty() || s.size() > 8) return false;
  v = 0;
  for (const char c : s) {
    int d = -1;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
    if (d < 0) return false;
    v = v << 4 | static_cast<std::uint32_t>(d);
  }
  return true;
}

}  // namespace

bool parse_candump_line(const std::string& line, LoggedFrame& out, std::string& why) {
  // (1700000000.123456) vcan0 123#DEADBEEF
  if (line.size() < 4 || line[0] != '(') return why = "no '(timestamp)'", false;
  const auto close = line.find(')');
  const auto dot = line.find('.');
  if (close == std::string::npos || dot == std::string::npos || dot > close) return why = "bad timestamp", false;
  char* end = nullptr;
  const long long sec = std::strtoll(line.c_str() + 1, &end, 10);
  if (end != line.c_str() + dot) return why = "bad timestamp", false;
  const std::string frac = line.substr(dot + 1, close - dot - 1);
  std::uint32_t frac_v = 0;
  if (frac.size() != 6 || frac.find_first_not_of("0123456789") != std::string::npos) return why = "bad timestamp", false;
  frac_v = static_cast<std::uint32_t>(std::strtoul(frac.c_str(), nullptr, 10));
  const auto sp1 = line.find(' ', close + 1);
  const auto sp2 = sp1 == std::string::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp1 == std::string::npos || sp2 == std::string::npos) return why = "no interface and frame fields", false;
  std::string fr = line.substr(sp2 + 1);
  while (!fr.empty() && (fr.back() == '\r' || fr.back() == ' ')) fr.pop_back();
  const auto hash = fr.find('#');
  if (hash == std::string::npos) return why = "no '#' in the frame", false;
  if (hash + 1 < fr.size() && fr[hash + 1] == '#') return why = "CAN FD", false;
  const std::string id_s = fr.substr(0, hash);
  std::uint32_t id = 0;
  if (!hex_value(id_s, id) || (id_s.size() != 3 && id_s.size() != 8)) return why = "bad id", false;
  hal::CanFrame f{};
  if (id_s.size() == 8) {
    if (id & 0x20000000u) {
      f.flags |= hal::kCanFlagError;
      id &= 0x1FFFFFFFu;
    } else {
      f.flags |= hal::kCanFlagExtended;
    }
  }
  f.id = id;
  const std::string data = fr.substr(hash + 1);
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    f.flags |= hal::kCanFlagRtr;
    std::uint32_t dlc = 0;
    if (data.size() > 1 && (!hex_value(data.substr(1, 1), dlc) || dlc > 8)) return why = "bad RTR length", false;
    f.dlc = static_cast<std::uint8_t>(dlc);
  } else {
    // candump -L may append "_<dlc>" for a raw DLC > 8 (len8_dlc); keep the payload part.
    const std::string bytes = data.substr(0, data.find('_'));
    if (bytes.size() % 2 != 0 || bytes.size() > 16) return why = "bad data length", false;
    for (std::size_t i = 0; i < bytes.size() / 2; ++i) {
      std::uint32_t b = 0;
      if (!hex_value(bytes.substr(2 * i, 2), b)) return why = "bad data byte", false;
      f.data[i] = static_cast<std::uint8_t>(b);
    }
    f.dlc = static_cast<std::uint8_t>(bytes.size() / 2);
  }
  out.time_us = static_cast<std::int64_t>(sec) * 1'000'000 + frac_v;
  out.frame = f;
  return true;
}

CandumpLog read_candump_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  CandumpLog log;
  std::string line, why;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    LoggedFrame f;
    if (parse_candump_line(line, f, why)) {
      log.frames.push_back(f);
    } else if (why == "CAN FD") {
      ++log.fd_frames_skipped;
    } else {
      throw std::runtime_error(path + ":" + std::to_string(n) + ": " + why);
    }
  }
  return log;
}

}  // namespace fj::sim::hil
