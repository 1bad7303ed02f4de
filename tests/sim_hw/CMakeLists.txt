# Simulated hardware (host_sim/include/fj/sim/sim_*.hpp, hardware_rig.hpp), label `unit`: the
# CAN medium, the ODrive-like drive, the link encoder and the lockstep rig.
fj_add_test(fj_sim_hw unit SOURCES
  sim_can_bus_test.cpp sim_drive_test.cpp sim_link_encoder_test.cpp hardware_rig_test.cpp static_can_bus_test.cpp
  LIBS fj_sim)
fj_add_test(fj_sim_cia402_drive unit SOURCES sim_cia402_drive_test.cpp sim_cia402_sdo_test.cpp LIBS fj_sim)
