# HAL: interfaces and value types only (header-only). Backends live in subfolders.
add_library(fj_hal INTERFACE)
target_include_directories(fj_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# Linux SocketCAN backend (raw CAN sockets on can0 / vcan0).
if(FJ_BUILD_HOST AND CMAKE_SYSTEM_NAME STREQUAL Linux)
  add_subdirectory(backends/socketcan)
endif()
