# SocketCAN backend of fj::hal::CanBus (Linux hosts only). May allocate in open(), never after.
add_library(fj_socketcan STATIC
  src/socket_can_open.cpp
  src/socket_can_io.cpp
  src/error_frame_state.cpp
  src/frame_conversion.cpp)
target_include_directories(fj_socketcan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fj_socketcan PUBLIC fj_hal PRIVATE fj_warnings)
