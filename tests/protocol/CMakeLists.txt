# Protocol and HAL value-type tests (label `unit`): codecs, the decoder front-end, a DBC
# cross-check by an independent reader (canmatrix), the bus-load computation, and a bounded
# libFuzzer run of the frame decoders (clang, compiled at test time: the main build is g++).

# Debian's interpreter, which is where python3-can and python3-canmatrix are installed.
set(FJ_SYSTEM_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with python3-can and python3-canmatrix")
set(FJ_CAN_DOCS ${PROJECT_SOURCE_DIR}/docs/can)

fj_add_test(fj_protocol_codec unit SOURCES
  odrive_cansimple_test.cpp link_encoder_frame_test.cpp frame_decoder_test.cpp
  drive_conversion_test.cpp waypoint_frame_test.cpp)
fj_add_test(fj_hal_types unit SOURCES hal_types_test.cpp)

# Every protocol and HAL header must build as firmware builds it: no exceptions, no RTTI.
add_library(fj_protocol_firmware_flags OBJECT firmware_flags_check.cpp)
target_link_libraries(fj_protocol_firmware_flags PRIVATE fj_core fj_odrive fj_cia402 fj_warnings)
target_compile_options(fj_protocol_firmware_flags PRIVATE -fno-exceptions -fno-rtti)

# Writes frames made by the C++ encoders as a candump log plus the values they carry.
add_executable(fj_protocol_dbc_dump dbc_frame_dump.cpp)
target_link_libraries(fj_protocol_dbc_dump PRIVATE fj_core fj_odrive fj_warnings)
target_include_directories(fj_protocol_dbc_dump PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
fj_tier_needs(unit fj_protocol_dbc_dump fj_protocol_firmware_flags)

add_test(NAME protocol_dbc_crosscheck
  COMMAND ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dbc_crosscheck.py
          --dump-tool $<TARGET_FILE:fj_protocol_dbc_dump>
          --dbc ${FJ_CAN_DOCS}/flexjoint.dbc
          --workdir ${CMAKE_CURRENT_BINARY_DIR}/dbc_crosscheck)
set_tests_properties(protocol_dbc_crosscheck PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120)

# The same cross-check for the CANopen bus of CiA 402 drives (docs/can/cia402.dbc).
add_executable(fj_protocol_cia402_dbc_dump cia402_dbc_dump.cpp)
target_link_libraries(fj_protocol_cia402_dbc_dump PRIVATE fj_cia402 fj_warnings)
fj_tier_needs(unit fj_protocol_cia402_dbc_dump)
add_test(NAME protocol_cia402_dbc_crosscheck
  COMMAND ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dbc_crosscheck.py
          --dump-tool $<TARGET_FILE:fj_protocol_cia402_dbc_dump>
          --dbc ${FJ_CAN_DOCS}/cia402.dbc
          --workdir ${CMAKE_CURRENT_BINARY_DIR}/cia402_dbc_crosscheck)
set_tests_properties(protocol_cia402_dbc_crosscheck PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120)

# The reference bus (two joints at 1 kHz, no streamed reference) must fit; the same bus with the
# waypoint stream is reported in the doc as the configuration it is (it does not fit the worst
# case: protocol.md says why and where the stream goes instead).
add_test(NAME protocol_bus_load
  COMMAND ${FJ_SYSTEM_PYTHON} ${FJ_CAN_DOCS}/bus_load.py
          --dbc ${FJ_CAN_DOCS}/flexjoint.dbc --exclude ^Waypoint_ --check-doc ${FJ_CAN_DOCS}/protocol.md
          --max-load-percent 80)
add_test(NAME protocol_bus_load_with_stream
  COMMAND ${FJ_SYSTEM_PYTHON} ${FJ_CAN_DOCS}/bus_load.py
          --dbc ${FJ_CAN_DOCS}/flexjoint.dbc --label "2 joints + streamed reference"
          --check-doc ${FJ_CAN_DOCS}/protocol.md --report-only)
add_test(NAME protocol_bus_load_with_stream_fd
  COMMAND ${FJ_SYSTEM_PYTHON} ${FJ_CAN_DOCS}/bus_load.py
          --dbc ${FJ_CAN_DOCS}/flexjoint.dbc --label "2 joints + streamed reference, link encoders on CAN FD"
          --fd ^LinkEnc --data-bitrate 5e6 --max-load-percent 80 --check-doc ${FJ_CAN_DOCS}/protocol.md)
# A 7-joint arm (docs/can/bus_load_7_joints.md): one bus is reported as not fitting; four buses,
# the planner on the fourth, must fit.
add_test(NAME protocol_bus_load_7_joints_one_bus
  COMMAND ${FJ_SYSTEM_PYTHON} ${FJ_CAN_DOCS}/bus_load.py
          --dbc ${FJ_CAN_DOCS}/flexjoint.dbc --joints 7 --exclude ^Waypoint_ --label "7 joints, one bus"
          --check-doc ${FJ_CAN_DOCS}/bus_load_7_joints.md --report-only)
add_test(NAME protocol_bus_load_7_joints_four_buses
  COMMAND ${FJ_SYSTEM_PYTHON} ${FJ_CAN_DOCS}/bus_load.py
          --dbc ${FJ_CAN_DOCS}/flexjoint.dbc --joints 7 --label "7 joints on 4 buses + streamed reference"
          --bus 0,1 --bus 2,3 --bus 4,5 --bus 6,planner --max-load-percent 80
          --check-doc ${FJ_CAN_DOCS}/bus_load_7_joints.md)
set_tests_properties(protocol_bus_load protocol_bus_load_with_stream protocol_bus_load_with_stream_fd
                     protocol_bus_load_7_joints_one_bus
                     protocol_bus_load_7_joints_four_buses PROPERTIES LABELS unit TIMEOUT 60)

# The fuzzer builds its own clang libFuzzer + ASan + UBSan binary: run once, in the sanitizer preset.
if(FJ_SANITIZE)
add_test(NAME protocol_fuzz_frame_decoder
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/fuzz)
set_tests_properties(protocol_fuzz_frame_decoder PROPERTIES
  LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 300)
# The whole receive path: composed FirmwareLoops fed frames, clocks and requests, seeded from HIL
# candump logs (run_fuzz_loop.sh). 1e6 inputs: 100 s of fuzzing here (10,000/s), plus the build.
add_test(NAME protocol_fuzz_firmware_loop
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz_loop.sh
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_loop 1000000 700)
set_tests_properties(protocol_fuzz_firmware_loop PROPERTIES
  LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 900)
# The scenario YAML and URDF loaders of host_sim, from their own sources (run_fuzz_loaders.sh):
# 10,000 inputs, about 13 s here (800/s), plus the build (about 60 s).
add_test(NAME protocol_fuzz_scenario_loader
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz_loaders.sh
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_loaders 10000 600)
set_tests_properties(protocol_fuzz_scenario_loader PROPERTIES
  LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
fj_add_test(fj_protocol_cia402 unit SOURCES cia402_test.cpp cia402_drive_bus_test.cpp multi_can_bus_test.cpp
            LIBS fj_cia402 fj_odrive)
# CANopen boot by SDO (CiA 301): the boot table, the SDO client against a scripted server.
fj_add_test(fj_protocol_canopen unit SOURCES canopen_boot_table_test.cpp canopen_sdo_client_test.cpp
            canopen_boot_test.cpp LIBS fj_cia402)

# The core without any drive protocol: fj_core alone, firmware flags (core_without_protocols_check.cpp).
add_library(fj_core_without_protocols OBJECT core_without_protocols_check.cpp)
target_link_libraries(fj_core_without_protocols PRIVATE fj_core fj_warnings)
target_compile_options(fj_core_without_protocols PRIVATE -fno-exceptions -fno-rtti)
fj_tier_needs(unit fj_core_without_protocols)
