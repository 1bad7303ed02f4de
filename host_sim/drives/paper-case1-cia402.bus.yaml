# The CiA 402 bus of paper-case1-cia402 (two simulated drives), for fj-canopen-config
# (docs/drives.md). Per node: its id, its EDS (relative to this file), the identity the boot
# sequence expects in 0x1018 (a field left out is not compared), and what it writes: rated
# torque 0x6076 [mN m, motor side], heartbeat producer 0x1017 [ms], RPDO timeout 0x1400 sub 5
# [ms, 0: not written; 20: twice the loop's 10 ms staleness limit, the drive stops on a silent
# master]. paper-case1-cia402 boots from this file (hardware.cia402_boot_bus).
nodes:
  - node_id: 1
    eds: flexjoint_cia402_sim.eds
    identity: {vendor_id: 0x464A5349, product_code: 0x00000402, revision: 0x00010000}
    rated_torque_mNm: 500
    heartbeat_ms: 100
    rpdo_timeout_ms: 20
  - node_id: 2
    eds: flexjoint_cia402_sim.eds
    identity: {vendor_id: 0x464A5349, product_code: 0x00000402, revision: 0x00010000}
    rated_torque_mNm: 500
    heartbeat_ms: 100
    rpdo_timeout_ms: 20
