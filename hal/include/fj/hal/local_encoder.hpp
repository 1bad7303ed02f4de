#pragma once
// An encoder read directly by the control board (SPI, quadrature timer), as opposed to a link
// encoder that is its own CAN node (fj/protocol/link_encoder_frame.hpp).
// Call contexts are defined in fj/hal/call_contexts.hpp.
#include <bit>
#include <cstdint>

#include "fj/hal/io_result.hpp"

namespace fj::hal {

class LocalEncoder {
 public:
  /// Context: loop. Writes the latest raw count into `counts` and returns at once. kOk: a
  /// reading taken since the previous call; kBusy: no new reading yet (`counts` holds the
  /// previous one); kError: the sensor reported a fault (CRC, magnet out of range) and
  /// `counts` is untouched. Incremental encoders wrap modulo 2^32 (use wrapped_delta_counts);
  /// absolute encoders report 0 .. counts_per_rev() - 1.
  virtual IoResult read(std::int32_t& counts) = 0;

  /// Context: any. Counts per revolution of the encoder shaft; constant, > 0.
  virtual std::uint32_t counts_per_rev() const = 0;

 protected:
  LocalEncoder() = default;
  LocalEncoder(const LocalEncoder&) = default;
  LocalEncoder& operator=(const LocalEncoder&) = default;
  ~LocalEncoder() = default;
};

// Counts moved from `before` to `now` for a counter that wraps modulo 2^32: exact as long as
// fewer than 2^31 counts pass between two reads. Unsigned subtraction, so no signed overflow.
constexpr std::int32_t wrapped_delta_counts(std::int32_t now, std::int32_t before) {
  return std::bit_cast<std::int32_t>(std::bit_cast<std::uint32_t>(now) -
                                     std::bit_cast<std::uint32_t>(before));
}

}  // namespace fj::hal
