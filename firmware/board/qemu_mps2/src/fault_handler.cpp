// HardFault (and MemManage/BusFault/UsageFault, aliased below): print the stacked
// program counter and the fault status registers, then end the run with a nonzero status so
// that a test under QEMU fails instead of hanging.
#include <cstdint>

#include "fj/board/console.hpp"
#include "fj/board/mps2_board.hpp"
#include "fj/board/semihosting.hpp"

namespace {

inline constexpr int kHardFaultExitStatus = 3;

std::uint32_t read_reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile const std::uint32_t*>(address);
}

}  // namespace

// `frame` is the exception stack frame: r0-r3, r12, lr, pc, xpsr (Armv7-M ARM, B1.5.6).
extern "C" [[noreturn]] void fj_report_fault(const std::uint32_t* frame) {
  fj::board::console()
      .text("fatal: hard fault pc=")
      .hex32(frame[6])
      .text(" lr=")
      .hex32(frame[5])
      .text(" cfsr=")
      .hex32(read_reg(fj::board::kCfsrAddress))
      .text(" hfsr=")
      .hex32(read_reg(fj::board::kHfsrAddress))
      .text("\n")
      .flush();
  fj::board::semihost_exit(kHardFaultExitStatus);
}

// Picks the stack the frame was pushed on (EXC_RETURN bit 2: 0 = MSP, 1 = PSP).
extern "C" __attribute__((naked)) void HardFault_Handler() {
  asm volatile(
      "tst lr, #4\n\t"
      "ite eq\n\t"
      "mrseq r0, msp\n\t"
      "mrsne r0, psp\n\t"
      "b fj_report_fault\n\t");
}

// Not enabled separately (SHCSR), so they escalate to HardFault anyway; routed to the same
// report for a board that enables them (LR still holds EXC_RETURN: a plain branch keeps it).
extern "C" __attribute__((naked)) void MemManage_Handler() { asm volatile("b HardFault_Handler"); }
extern "C" __attribute__((naked)) void BusFault_Handler() { asm volatile("b HardFault_Handler"); }
extern "C" __attribute__((naked)) void UsageFault_Handler() { asm volatile("b HardFault_Handler"); }
