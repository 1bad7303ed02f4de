// Board self-test image: checks what the port promises, under QEMU with -icount shift=0
// (1 instruction = 1 ns of virtual time):
//  - .data copied and .bss zeroed by the reset handler, static constructors run;
//  - the FPU enabled (a float computation that needs it);
//  - SysTick counts at kCoreClock_hz: a loop of a known instruction count (2 per iteration)
//    must take instructions * 1 ns * 25 MHz counts;
//  - FJ_SELFTEST_FAULT: an undefined instruction must reach HardFault, print and exit 3.
// Prints `SELFTEST systick_counts=N expected=M` and exits 0 when every check holds.
#include <cstdint>

#include "fj/board/console.hpp"
#include "fj/board/systick.hpp"

namespace {

int g_data_word = 0x1234;  // .data
int g_bss_word;            // .bss
struct Constructed {
  int value;
  Constructed() : value(g_data_word + 1) {}
};
Constructed g_constructed;  // dynamic initialisation: init_array
volatile float g_float_input = 1.5f;

// 2 * iterations instructions: `subs` + taken `bne` per iteration (Thumb-2, no stalls in QEMU).
[[gnu::noinline]] void spin(std::uint32_t iterations) {
  asm volatile(
      "1: subs %0, %0, #1\n\t"
      "bne 1b\n\t"
      : "+r"(iterations)
      :
      : "cc");
}

}  // namespace

int main() {
  auto& c = fj::board::console();
  int failures = 0;
  if (g_data_word != 0x1234 || g_bss_word != 0 || g_constructed.value != 0x1235) {
    c.text("SELFTEST data/bss/constructors wrong\n");
    ++failures;
  }
  const float f = g_float_input * 2.0f;
  if (f != 3.0f) {
    c.text("SELFTEST float wrong\n");
    ++failures;
  }
#ifdef FJ_SELFTEST_FAULT
  asm volatile("udf #0");
#endif
  constexpr std::uint32_t kIterations = 200'000;  // 400 000 instructions = 0.4 ms at shift 0
  constexpr std::uint32_t kExpectedCounts =
      static_cast<std::uint32_t>(2ull * kIterations * fj::board::kCoreClock_hz / 1'000'000'000ull);
  fj::board::systick_start(fj::board::kSysTickMaxReload + 1);  // 0.67 s range at 25 MHz
  const std::uint32_t start = fj::board::systick_value();
  spin(kIterations);
  const std::uint32_t end = fj::board::systick_value();
  fj::board::systick_stop();
  // Modulo the 24-bit counter: the first read may still see the cleared value 0 before the
  // reload; the stretch is far shorter than one wrap.
  const std::uint32_t counts = (start - end) & fj::board::kSysTickMaxReload;
  c.text("SELFTEST systick_counts=").u64(counts).text(" expected=").u64(kExpectedCounts).text("\n");
  // 1 % covers the few instructions around the loop and the reads.
  if (counts + kExpectedCounts / 100 < kExpectedCounts || counts > kExpectedCounts + kExpectedCounts / 100)
    ++failures;
  return failures == 0 ? 0 : 2;
}

// systick_start enables the SysTick interrupt; its range (0.67 s) exceeds the measured stretch,
// so this handler only runs when the check above fails anyway.
extern "C" void SysTick_Handler() {}
