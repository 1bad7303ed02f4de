# Simulated hardware (host_sim/include/fj/sim/sim_*.hpp, hardware_rig.hpp), label `unit`: the
# CAN medium, the ODrive-like drive, the link encoder and the lockstep rig.
fj_add_test(fj_sim_hw unit SOURCES
  sim_can_bus_test.cpp sim_drive_test.cpp sim_link_encoder_test.cpp hardware_rig_test.cpp static_can_bus_test.cpp
  LIBS fj_sim)
fj_add_test(fj_sim_cia402_drive unit SOURCES sim_cia402_drive_test.cpp sim_cia402_sdo_test.cpp cia402_fault_keys_test.cpp
            LIBS fj_sim)
# The master's boot by SDO (Cia402DriveBus) against that drive, its faults named.
fj_add_test(fj_cia402_sdo_boot unit SOURCES cia402_sdo_boot_test.cpp LIBS fj_sim)
# The boot table file fj-canopen-config writes, read back as fj-controller --boot-table does.
fj_add_test(fj_canopen_boot_table_file unit SOURCES canopen_boot_table_file_test.cpp LIBS fj_sim)
# EDS files and fj-canopen-config (libinih; host_sim/drives/).
if(TARGET fj_canopen_eds)
  fj_add_test(fj_canopen_eds_test unit SOURCES canopen_eds_test.cpp LIBS fj_canopen_eds)
  target_compile_definitions(fj_canopen_eds_test PRIVATE FJ_DRIVES_DIR="${PROJECT_SOURCE_DIR}/host_sim/drives")
  # A scenario's hardware.cia402_boot_bus: the drives boot from its EDS-derived tables.
  fj_add_test(fj_cia402_boot_bus unit SOURCES cia402_boot_bus_test.cpp LIBS fj_sim)
  target_compile_definitions(fj_cia402_boot_bus PRIVATE FJ_DRIVES_DIR="${PROJECT_SOURCE_DIR}/host_sim/drives")
  add_test(NAME fj_canopen_config_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fj_canopen_config_test.sh
           $<TARGET_FILE:fj-canopen-config> ${PROJECT_SOURCE_DIR}/host_sim/drives)
  set_tests_properties(fj_canopen_config_cli PROPERTIES LABELS unit)
  fj_tier_needs(unit fj-canopen-config)
endif()
