#include "fj/board/semihosting.hpp"

namespace fj::board {
namespace {

// Operation numbers and the exit reason (Arm semihosting specification v2.0).
constexpr int kSysWrite0 = 0x04;
constexpr int kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026u;

int semihost_call(int operation, const void* argument) {
  register int r0 asm("r0") = operation;
  register const void* r1 asm("r1") = argument;
  asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void semihost_write0(const char* text) { semihost_call(kSysWrite0, text); }

void semihost_exit(int status) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(status)};
  semihost_call(kSysExitExtended, block);
  for (;;) asm volatile("wfi");  // not reached under QEMU
}

}  // namespace fj::board
