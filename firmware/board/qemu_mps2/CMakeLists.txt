# Reference board port: QEMU mps2-an386 (Cortex-M4F) and mps2-an500 (Cortex-M7). Same memory
# map and clocks on both; the core variant comes from the toolchain flag file.
add_library(fj_board_qemu_mps2 OBJECT
  src/startup.cpp src/fault_handler.cpp src/semihosting.cpp src/systick.cpp src/console.cpp
  src/libc_hooks.cpp)
target_include_directories(fj_board_qemu_mps2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fj_board_qemu_mps2 PRIVATE fj_warnings)
target_compile_options(fj_board_qemu_mps2 PRIVATE -fstack-usage)
set(FJ_BOARD_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld CACHE INTERNAL "")
# An OBJECT library: the startup object defines the vector table and the reset handler, which
# nothing references, so it must be linked as an object, not pulled from an archive.
target_link_options(fj_board_qemu_mps2 INTERFACE -T${FJ_BOARD_LINKER_SCRIPT})
set_property(TARGET fj_board_qemu_mps2 APPEND PROPERTY INTERFACE_LINK_DEPENDS ${FJ_BOARD_LINKER_SCRIPT})

if(FJ_TARGET_CORE STREQUAL "cortex-m4f")
  set(FJ_QEMU_MACHINE mps2-an386 CACHE STRING "QEMU machine of this core")
elseif(FJ_TARGET_CORE STREQUAL "cortex-m7")
  set(FJ_QEMU_MACHINE mps2-an500 CACHE STRING "QEMU machine of this core")
else()
  message(FATAL_ERROR "qemu_mps2: no QEMU machine for core '${FJ_TARGET_CORE}'")
endif()
