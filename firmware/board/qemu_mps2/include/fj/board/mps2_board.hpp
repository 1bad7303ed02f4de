#pragma once
// Chip and board facts of QEMU's MPS2 FPGA-image models used as the reference port:
// mps2-an386 (Cortex-M4F) and mps2-an500 (Cortex-M7). Evidence: QEMU 7.2 hw/arm/mps2.c (the
// AN385-family memory map, SYSCLK 25 MHz wired to the Armv7-M "cpuclk" input, REFCLK 1 MHz)
// and the Armv7-M Architecture Reference Manual (system control space addresses).
#include <cstdint>

namespace fj::board {

// ZBT SSRAM1 at 0x00000000 (4 MiB) holds the image and the vector table (QEMU loads -kernel
// there); ZBT SSRAM2&3 at 0x20000000 (4 MiB) is data RAM. Both are plain RAM in QEMU.
inline constexpr std::uint32_t kImageBase = 0x00000000u;
inline constexpr std::uint32_t kImageSize_bytes = 4u * 1024u * 1024u;
inline constexpr std::uint32_t kRamBase = 0x20000000u;
inline constexpr std::uint32_t kRamSize_bytes = 4u * 1024u * 1024u;

// The processor clock, which feeds SysTick when CTRL.CLKSOURCE = 1. Measured here: 25 000
// SysTick counts per 1 ms of QEMU virtual time (tests/pil/systick_clock check, docs/porting.md).
inline constexpr std::uint32_t kCoreClock_hz = 25'000'000u;

// Armv7-M system control space.
inline constexpr std::uintptr_t kCpacrAddress = 0xE000ED88u;   // coprocessor access control
inline constexpr std::uintptr_t kSysTickBase = 0xE000E010u;    // CTRL, LOAD, VAL, CALIB
inline constexpr std::uintptr_t kIcsrAddress = 0xE000ED04u;    // interrupt control and state
inline constexpr std::uintptr_t kShpr3Address = 0xE000ED20u;   // SysTick/PendSV priority
inline constexpr std::uintptr_t kCfsrAddress = 0xE000ED28u;    // configurable fault status
inline constexpr std::uintptr_t kHfsrAddress = 0xE000ED2Cu;    // hard fault status

// External interrupt lines of the AN385-family images in QEMU ("num-irq" = 32).
inline constexpr int kExternalIrqCount = 32;

}  // namespace fj::board
