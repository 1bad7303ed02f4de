#pragma once
// SysTick as the loop timer: a 24-bit down-counter clocked by the core clock that reloads from
// LOAD and raises the SysTick exception on every wrap. The application defines
// `extern "C" void SysTick_Handler()` (the loop context); the board's weak default does nothing.
#include <cstdint>

#include "fj/board/mps2_board.hpp"

namespace fj::board {

inline constexpr std::uint32_t kSysTickMaxReload = 0x00FF'FFFFu;

// Core-clock counts in one loop period; compile-time checked against the 24-bit counter.
constexpr std::uint32_t systick_counts_per_period(std::uint32_t rate_hz) {
  return kCoreClock_hz / rate_hz;
}
static_assert(systick_counts_per_period(1000) == 25'000, "1 kHz must divide the 25 MHz clock");
static_assert(systick_counts_per_period(1000) - 1 <= kSysTickMaxReload);
static_assert(kCoreClock_hz % 1000 == 0);

/// Context: background, before the loop starts. Programs LOAD = counts_per_period - 1, clears
/// the counter, selects the core clock, enables the counter and its interrupt at the lowest
/// priority used here (0: nothing else is enabled on this board).
void systick_start(std::uint32_t counts_per_period);

/// Context: any. Stops the counter and its interrupt.
void systick_stop();

/// Context: any. The current counter value (counts down from LOAD to 0, then reloads).
std::uint32_t systick_value();

/// Context: any. True while a SysTick exception is pending (ICSR.PENDSTSET): read at the end of
/// the tick, it means the next period already began, i.e. the tick overran its deadline.
bool systick_interrupt_pending();

/// Context: any. LOAD + 1, the counts in one period.
std::uint32_t systick_period_counts();

}  // namespace fj::board
