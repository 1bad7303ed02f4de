# Build variant: Cortex-M4F (single-precision FPv4-SP, hard-float ABI), e.g. QEMU mps2-an386.
# On this core only float is in hardware: double arithmetic becomes __aeabi_d* library calls,
# which the tick path must not contain (tests/pil checks the disassembly).
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
set(FJ_TARGET_CORE cortex-m4f CACHE STRING "Target core of this build")
set(FJ_CORE_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/bare-metal-common.cmake)
