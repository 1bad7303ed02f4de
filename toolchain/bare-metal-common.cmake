# Flags shared by every bare-metal core variant; included by the per-core files after they set
# FJ_CORE_FLAGS. The firmware's rules: no exceptions, no RTTI, no guarded statics (there is no
# thread library; statics are built by the reset handler before main), dead code removed per
# function/object, newlib-nano for the few libc/libm routines used (memcpy, sinf, ...).
# -nostartfiles: the board port provides the vector table and reset handler (no crt0).
# No --specs=rdimon.specs: output goes through the board's own semihosting calls, because
# newlib's stdio would link malloc (stdio buffers, dtoa's Balloc) into the image.
set(FJ_BARE_METAL_CXX_FLAGS
    "-fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit -ffunction-sections -fdata-sections")
set(CMAKE_C_FLAGS_INIT "${FJ_CORE_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${FJ_CORE_FLAGS} ${FJ_BARE_METAL_CXX_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${FJ_CORE_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "${FJ_CORE_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections -Wl,--print-memory-usage")
# -O2 (not CMake's default -O3 for Release): the usual firmware trade-off of speed against
# flash; -g only adds non-loaded debug sections (the footprint test counts loaded ones).
set(CMAKE_C_FLAGS_RELEASE_INIT "-O2 -g -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELEASE_INIT "-O2 -g -DNDEBUG")
