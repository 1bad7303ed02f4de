# Compiler and find-root settings for Debian's bare-metal Arm GCC (gcc-arm-none-eabi 12.2).
# Nothing here depends on the core: the per-core flag files (cortex-m4f.cmake, cortex-m7.cmake)
# include this file and add the -mcpu/-mfpu variant. Use those files as CMAKE_TOOLCHAIN_FILE.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "objcopy for the target")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "size for the target")

# A bare-metal compiler cannot link a hosted test program: check the compiler with a library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Libraries and headers come from the newlib sysroot; programs (python3, qemu) from the host.
# Packages may come from the host too: the only one the firmware uses is Eigen, which is
# header-only and architecture-independent (its config lives in /usr/share/eigen3/cmake).
set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
