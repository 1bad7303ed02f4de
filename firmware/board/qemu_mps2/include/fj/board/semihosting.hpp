#pragma once
// Output and exit through Arm semihosting (BKPT 0xAB on M-profile). Under QEMU it needs
// `-semihosting-config enable=on,target=native`; on a real board without a debugger attached a
// BKPT escalates to HardFault, so production builds route the console elsewhere (porting.md).
// Operation numbers: Arm "Semihosting for AArch32 and AArch64", v2.0.
#include <cstdint>

namespace fj::board {

/// Context: background (it stops the core while the host serves the call: never from the loop).
/// Writes a NUL-terminated string to the host's console.
void semihost_write0(const char* text);

/// Context: any. Ends the emulation with `status` as QEMU's exit code (SYS_EXIT_EXTENDED with
/// ADP_Stopped_ApplicationExit). Does not return.
[[noreturn]] void semihost_exit(int status);

}  // namespace fj::board
