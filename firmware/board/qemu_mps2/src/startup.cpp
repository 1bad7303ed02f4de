// Vector table and reset handler for the Armv7-M cores of the QEMU MPS2 images.
// Layout (Armv7-M ARM, B1.5.3): word 0 initial MSP, word 1 reset, then NMI, HardFault,
// MemManage, BusFault, UsageFault, 4 reserved, SVCall, DebugMonitor, reserved, PendSV, SysTick,
// then the external interrupts. QEMU reads words 0 and 1 from address 0 at reset.
#include <cstdint>

#include "fj/board/mps2_board.hpp"
#include "fj/board/semihosting.hpp"

extern "C" {
// Symbols of the linker script (mps2.ld).
extern std::uint32_t __stack_top;
extern std::uint32_t __data_load_start, __data_start, __data_end;
extern std::uint32_t __bss_start, __bss_end;
using InitFn = void (*)();
extern InitFn __preinit_array_start[], __preinit_array_end[];
extern InitFn __init_array_start[], __init_array_end[];

// The application's main, under another C++ name: C++ forbids calling ::main, the reset handler
// must. The assembler name is the same symbol.
int application_main() __asm__("main");
[[noreturn]] void Reset_Handler();
void Default_Handler();
// fault_handler.cpp: HardFault and the configurable faults (aliases of it there).
void HardFault_Handler();
void MemManage_Handler();
void BusFault_Handler();
void UsageFault_Handler();
void NMI_Handler() __attribute__((weak, alias("Default_Handler")));
void SVC_Handler() __attribute__((weak, alias("Default_Handler")));
void DebugMon_Handler() __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler() __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler() __attribute__((weak, alias("Default_Handler")));
}

namespace {

using Vector = void (*)();
constexpr int kSystemVectors = 16;

struct VectorTable {
  std::uint32_t* initial_sp;
  Vector system[kSystemVectors - 1];
  Vector external[fj::board::kExternalIrqCount];
};

}  // namespace

// Placed at the image base by the linker script (KEEP: nothing references it).
__attribute__((section(".vectors"), used)) const VectorTable g_vector_table = {
    &__stack_top,
    {Reset_Handler, NMI_Handler, HardFault_Handler, MemManage_Handler, BusFault_Handler,
     UsageFault_Handler, nullptr, nullptr, nullptr, nullptr, SVC_Handler, DebugMon_Handler,
     nullptr, PendSV_Handler, SysTick_Handler},
    {Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler}};
static_assert(sizeof(VectorTable) == 4 * (16 + fj::board::kExternalIrqCount));

// An interrupt nobody claimed: report it like a fault (the exception number is in IPSR).
extern "C" void Default_Handler() {
  std::uint32_t ipsr = 0;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  fj::board::semihost_write0("fatal: unexpected exception\n");
  fj::board::semihost_exit(static_cast<int>(100 + (ipsr & 0x1FFu)));
}

// Runs before anything that may touch the FPU (no float code here), then C++ initialisation.
extern "C" [[noreturn]] void Reset_Handler() {
  // CP10 and CP11 full access (CPACR bits 20-23); the barriers make the new state visible to
  // the next instruction (Armv7-M ARM, B3.2.20).
  auto* cpacr = reinterpret_cast<volatile std::uint32_t*>(fj::board::kCpacrAddress);
  *cpacr = *cpacr | (0xFu << 20);
  asm volatile("dsb\n\tisb" ::: "memory");

  const std::uint32_t* src = &__data_load_start;
  for (std::uint32_t* dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = &__bss_start; dst < &__bss_end;) *dst++ = 0;

  for (InitFn* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (InitFn* f = __init_array_start; f < __init_array_end; ++f) (*f)();

  const int status = application_main();
  fj::board::semihost_exit(status);
}
