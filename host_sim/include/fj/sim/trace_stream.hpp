#pragma once
// Traces written row by row, in bounded memory, for runs of any length (fj-sim's firmware path,
// fj-controller, fj-plant, fj-hil's join):
//  - TraceWriter: the file write_trace_csv writes, byte for byte (same header, the same
//    shortest round-trip decimals), one row at a time.
//  - StreamingTrackingMetrics: tracking_metrics (runner.hpp) over the rows seen so far, the
//    same numbers bit for bit (the same rows summed in the same order), keeping only the last
//    window's rows.
//  - resident_memory_kib(): this process's VmRSS (/proc/self/status).
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstddef>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fj/sim/runner.hpp"

namespace fj::sim {

class TraceWriter {
 public:
  TraceWriter() = default;
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;
  ~TraceWriter() {
    if (f_) std::fclose(f_);
  }

  // Creates `path` and writes the header. Throws std::runtime_error if it cannot.
  void open(const std::string& path, const std::vector<std::string>& columns) {
    if (f_) throw std::runtime_error(path + ": trace already open");
    f_ = std::fopen(path.c_str(), "w");
    if (!f_) throw std::runtime_error(path + ": cannot write");
    path_ = path;
    width_ = columns.size();
    for (std::size_t c = 0; c < columns.size(); ++c) std::fprintf(f_, "%s%s", c ? "," : "", columns[c].c_str());
    std::fputc('\n', f_);
    line_.assign(width_ * 32 + 1, '\0');
  }
  bool is_open() const { return f_ != nullptr; }

  // One row of width() values. No allocation (stdio's buffer is the FILE's).
  void row(const double* v) {
    char* p = line_.data();
    char* const end = line_.data() + line_.size();
    for (std::size_t c = 0; c < width_; ++c) {
      if (c) *p++ = ',';
      p = std::to_chars(p, end, v[c]).ptr;
    }
    *p++ = '\n';
    std::fwrite(line_.data(), 1, static_cast<std::size_t>(p - line_.data()), f_);
    ++rows_;
  }
  std::size_t rows() const { return rows_; }
  std::size_t width() const { return width_; }

  // Throws std::runtime_error when a write failed.
  void close() {
    if (!f_) return;
    const bool bad = std::ferror(f_) != 0;
    const bool closed = std::fclose(f_) == 0;
    f_ = nullptr;
    if (bad || !closed) throw std::runtime_error(path_ + ": write failed");
  }

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  std::size_t width_ = 0;
  std::size_t rows_ = 0;
  std::vector<char> line_;
};

// tracking_metrics(table, joints, period_s, window_s) of the table made of the rows add()ed,
// without the table: max |tau| over every row; rms and max |el| over the last window, taken
// from a ring of the last rows. The window's rows have t >= t_end - window_s + period_s / 2
// and rows are at least one period apart, so they are among the last window_s / period_s + 2.
class StreamingTrackingMetrics {
 public:
  // Column indices of t, el_1 and tau_1 in the rows add() gets (el_j = c_el + j - 1, ...).
  StreamingTrackingMetrics(int joints, double period_s, double window_s, std::size_t c_t, std::size_t c_el,
                           std::size_t c_tau)
      : n_(static_cast<std::size_t>(joints)), period_s_(period_s), window_s_(window_s), c_t_(c_t),
        c_el_(c_el), c_tau_(c_tau),
        cap_(static_cast<std::size_t>(std::ceil(window_s / period_s)) + 2),
        ring_(cap_ * (1 + n_), 0.0), max_tau_(n_, 0.0) {}

  // One row (as written to the trace). No allocation.
  void add(const double* row) {
    for (std::size_t j = 0; j < n_; ++j) max_tau_[j] = std::max(max_tau_[j], std::fabs(row[c_tau_ + j]));
    double* slot = &ring_[(rows_ % cap_) * (1 + n_)];
    slot[0] = row[c_t_];
    for (std::size_t j = 0; j < n_; ++j) slot[1 + j] = row[c_el_ + j];
    ++rows_;
  }
  std::size_t rows() const { return rows_; }

  TrackingMetrics result() const {
    TrackingMetrics m;
    m.rms_error_rad.assign(n_, 0.0);
    m.max_abs_error_rad.assign(n_, 0.0);
    m.max_abs_torque_Nm = max_tau_;
    if (rows_ == 0) return m;
    const std::size_t kept = std::min(rows_, cap_);
    const double t_end = ring_[((rows_ - 1) % cap_) * (1 + n_)];
    const double window_start = std::max(0.0, t_end - window_s_ + 0.5 * period_s_);
    std::size_t count = 0;
    for (std::size_t r = rows_ - kept; r < rows_; ++r) {  // oldest first, as tracking_metrics
      const double* slot = &ring_[(r % cap_) * (1 + n_)];
      if (slot[0] < window_start) continue;
      ++count;
      for (std::size_t j = 0; j < n_; ++j) {
        const double e = slot[1 + j];
        m.rms_error_rad[j] += e * e;
        m.max_abs_error_rad[j] = std::max(m.max_abs_error_rad[j], std::fabs(e));
      }
    }
    for (auto& v : m.rms_error_rad) v = count ? std::sqrt(v / static_cast<double>(count)) : 0.0;
    return m;
  }

 private:
  std::size_t n_;
  double period_s_, window_s_;
  std::size_t c_t_, c_el_, c_tau_;
  std::size_t cap_;
  std::vector<double> ring_;  // per slot: t, el_1..el_n
  std::vector<double> max_tau_;
  std::size_t rows_ = 0;
};

// A file write_trace_csv (or TraceWriter) wrote, read one row at a time; the same checks as
// read_trace_csv (a header of names, then rows of numbers as wide as the header), errors as
// std::runtime_error naming the file and line.
class TraceReader {
 public:
  explicit TraceReader(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw std::runtime_error(path + ": cannot read");
    std::string line;
    if (!std::getline(in_, line) || line.empty()) throw std::runtime_error(path + ": no header line");
    for (std::size_t a = 0;;) {
      const std::size_t b = line.find(',', a);
      columns_.push_back(line.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (columns_.back().empty()) throw std::runtime_error(path + ": empty column name in the header");
      if (b == std::string::npos) break;
      a = b + 1;
    }
    row_.resize(columns_.size());
  }
  const std::vector<std::string>& columns() const { return columns_; }
  // Throws std::runtime_error if absent.
  std::size_t column(const std::string& name) const {
    for (std::size_t c = 0; c < columns_.size(); ++c)
      if (columns_[c] == name) return c;
    throw std::runtime_error(path_ + ": no column " + name);
  }
  // The next row into row(); false at the end of the file.
  bool next() {
    if (!std::getline(in_, line_)) return false;
    ++lineno_;
    const char* p = line_.c_str();
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(p, &end);
      const char want = c + 1 < columns_.size() ? ',' : '\0';
      if (end == p || *end != want || errno == ERANGE)
        throw std::runtime_error(path_ + ":" + std::to_string(lineno_) + ": expected " +
                                 std::to_string(columns_.size()) + " numbers");
      row_[c] = v;
      p = end + (want ? 1 : 0);
    }
    return true;
  }
  const std::vector<double>& row() const { return row_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::vector<std::string> columns_;
  std::vector<double> row_;
  std::string line_;
  std::size_t lineno_ = 1;
};

// VmRSS of this process [KiB] (/proc/self/status); -1 where it cannot be read.
inline long resident_memory_kib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) {
      long kib = -1;
      const char* p = line.c_str() + 6;
      while (*p == ' ' || *p == '\t') ++p;
      std::from_chars(p, line.c_str() + line.size(), kib);
      return kib;
    }
  return -1;
}

// RSS samples at fixed fractions of a run: sample(i) at ticks round(0.1 * ticks) and at the
// end (finish()), for summary.json's "resident_memory".
class ResidentMemorySamples {
 public:
  explicit ResidentMemorySamples(std::size_t ticks) : at_10_(ticks / 10) {}
  void tick(std::size_t i) {
    if (i == at_10_) at_10_kib_ = resident_memory_kib();
  }
  void finish() { at_end_kib_ = resident_memory_kib(); }
  // {"vmrss_kib_at_10_percent", "vmrss_kib_at_end", "growth_kib"}
  nlohmann::json json() const {
    return nlohmann::json{{"vmrss_kib_at_10_percent", at_10_kib_},
                {"vmrss_kib_at_end", at_end_kib_},
                {"growth_kib", at_10_kib_ >= 0 && at_end_kib_ >= 0 ? at_end_kib_ - at_10_kib_ : 0}};
  }

 private:
  std::size_t at_10_;
  long at_10_kib_ = -1, at_end_kib_ = -1;
};

}  // namespace fj::sim
