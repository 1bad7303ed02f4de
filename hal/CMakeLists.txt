# HAL: interfaces and value types only (header-only). Backends live in subfolders.
add_library(fj_hal INTERFACE)
target_include_directories(fj_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
