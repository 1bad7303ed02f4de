#pragma once
// Formatted output for reports, over semihosting, without newlib's stdio (which would bring
// malloc into the image: stdio buffers and dtoa's Balloc). Line-buffered in a fixed buffer.
// Context: background only. Not for the tick path (a double is formatted in software on M4F).
#include <cstddef>
#include <cstdint>

namespace fj::board {

class Console {
 public:
  Console& text(const char* s);
  Console& u64(std::uint64_t v);
  Console& i64(std::int64_t v);
  Console& hex32(std::uint32_t v);
  // Decimal scientific notation with 10 significant digits (relative error <= 5e-10 plus the
  // few ulps of the scaling), "null" for NaN/inf so that the output stays JSON.
  Console& real(double v);
  Console& flush();  // writes out what is buffered

 private:
  void put(char c);
  static constexpr std::size_t kCapacity = 256;
  char buf_[kCapacity + 1] = {};
  std::size_t len_ = 0;
};

Console& console();

}  // namespace fj::board
