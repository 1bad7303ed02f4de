# HAL: interfaces and value types only (header-only). Backends live in subfolders.
add_library(fj_hal INTERFACE)
target_include_directories(fj_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# Drive protocols (header-only, portable: the MCU images use them too).
add_subdirectory(backends/odrive)
add_subdirectory(backends/cia402)

# Linux SocketCAN backend (raw CAN sockets on can0 / vcan0).
if(FJ_BUILD_HOST AND CMAKE_SYSTEM_NAME STREQUAL Linux)
  add_subdirectory(backends/socketcan)
endif()
