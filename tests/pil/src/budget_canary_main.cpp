// Budget canary: an image that breaks the rules on purpose (heap in the tick, a double on the
// M4F tick path), so that the budget checkers are shown to fail on a violation. Its tests are
// marked WILL_FAIL; if a checker stopped detecting these, they would fail.
#include <cstdint>
#include <new>

#include "fj/board/systick.hpp"

extern "C" {
// A bump allocator so that newlib's malloc links (the real images have no _sbrk at all).
extern std::uint32_t __bss_end;
void* _sbrk(std::intptr_t increment) {
  static char* brk = reinterpret_cast<char*>(&__bss_end) + 1024;
  char* previous = brk;
  brk += increment;
  return previous;
}
}

namespace {
volatile double g_gain = 1.5;
volatile float g_out = 0.0f;
int* volatile g_cell = nullptr;
}  // namespace

extern "C" void SysTick_Handler() {
  g_out = static_cast<float>(g_gain * 2.0);  // double arithmetic: __aeabi_dmul on the M4F
  g_cell = new int(1);                        // operator new -> malloc
}

int main() {
  fj::board::systick_start(25'000);
  while (g_cell == nullptr) asm volatile("wfi");
  fj::board::systick_stop();
  return 0;
}
