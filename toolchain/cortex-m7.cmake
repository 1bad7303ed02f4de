# Build variant: Cortex-M7 with the double-precision FPv5-D16 (hard-float ABI), e.g. QEMU
# mps2-an500. Both float and double are in hardware.
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
set(FJ_TARGET_CORE cortex-m7 CACHE STRING "Target core of this build")
set(FJ_CORE_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
include(${CMAKE_CURRENT_LIST_DIR}/bare-metal-common.cmake)
