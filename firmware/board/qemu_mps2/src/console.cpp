#include "fj/board/console.hpp"

#include <cmath>

#include "fj/board/semihosting.hpp"

namespace fj::board {

Console& console() {
  static Console instance;  // constant-initialised: no guard, no constructor call
  return instance;
}

void Console::put(char c) {
  if (len_ == kCapacity) flush();
  buf_[len_++] = c;
  if (c == '\n') flush();
}

Console& Console::flush() {
  if (len_ == 0) return *this;
  buf_[len_] = '\0';
  semihost_write0(buf_);
  len_ = 0;
  return *this;
}

Console& Console::text(const char* s) {
  while (*s != '\0') put(*s++);
  return *this;
}

Console& Console::u64(std::uint64_t v) {
  char digits[20];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0);
  while (n > 0) put(digits[--n]);
  return *this;
}

Console& Console::i64(std::int64_t v) {
  if (v < 0) {
    put('-');
    return u64(static_cast<std::uint64_t>(-(v + 1)) + 1u);
  }
  return u64(static_cast<std::uint64_t>(v));
}

Console& Console::hex32(std::uint32_t v) {
  text("0x");
  for (int shift = 28; shift >= 0; shift -= 4) put("0123456789abcdef"[(v >> shift) & 0xFu]);
  return *this;
}

Console& Console::real(double v) {
  if (!std::isfinite(v)) return text("null");
  if (v == 0.0) return text("0");
  if (v < 0.0) {
    put('-');
    v = -v;
  }
  constexpr std::int64_t kTenDigits = 10'000'000'000;  // 10 significant digits
  int exponent = static_cast<int>(std::floor(std::log10(v)));
  double mantissa = v / std::pow(10.0, exponent);
  if (mantissa < 1.0) {  // log10 rounded up across a power of ten
    mantissa *= 10.0;
    --exponent;
  } else if (mantissa >= 10.0) {
    mantissa /= 10.0;
    ++exponent;
  }
  std::int64_t digits = std::llround(mantissa * 1e9);
  if (digits >= kTenDigits) {
    digits /= 10;
    ++exponent;
  }
  char out[10];
  for (int i = 9; i >= 0; --i) {
    out[i] = static_cast<char>('0' + digits % 10);
    digits /= 10;
  }
  put(out[0]);
  put('.');
  for (int i = 1; i < 10; ++i) put(out[i]);
  put('e');
  return i64(exponent);
}

}  // namespace fj::board
