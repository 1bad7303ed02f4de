# ODrive CANSimple: the codec and the DriveBus for N drives (odrive_drive_bus.hpp). Header-only,
# on the HAL's headers alone; the firmware core does not link it, so it cannot include it: only a
# composition root (a board's main, a host tool) chooses this protocol.
add_library(fj_odrive INTERFACE)
target_include_directories(fj_odrive INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fj_odrive INTERFACE fj_hal)
