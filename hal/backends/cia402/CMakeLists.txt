# CANopen CiA 301 / CiA 402 (cyclic synchronous torque): the codec and the DriveBus for N
# servo drives. Header-only, on the HAL's headers alone; linked by composition roots only, never
# by the firmware core.
add_library(fj_cia402 INTERFACE)
target_include_directories(fj_cia402 INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fj_cia402 INTERFACE fj_hal)
