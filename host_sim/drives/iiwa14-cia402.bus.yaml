# The CiA 402 bus of iiwa14-adaptive-cia402: seven simulated drives, one per joint of the LBR
# iiwa 14, nodes 1..7 in joint order. fj-sim, fj-controller and the PIL image boot them by SDO
# from the tables fj-canopen-config makes of this file and each drive's EDS (docs/drives.md).
# Per node: its id, its EDS (relative to this file), the identity the boot compares with 0x1018,
# the rated torque 0x6076 [mN m, motor side: 50 N m at the joint through the 100:1 gear], the
# heartbeat producer 0x1017 [ms] and the RPDO timeout 0x1400 sub 5 [ms: twice the loop's 10 ms
# staleness limit, the drive stops on a silent master].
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
  - node_id: 3
    eds: flexjoint_cia402_sim.eds
    identity: {vendor_id: 0x464A5349, product_code: 0x00000402, revision: 0x00010000}
    rated_torque_mNm: 500
    heartbeat_ms: 100
    rpdo_timeout_ms: 20
  - node_id: 4
    eds: flexjoint_cia402_sim.eds
    identity: {vendor_id: 0x464A5349, product_code: 0x00000402, revision: 0x00010000}
    rated_torque_mNm: 500
    heartbeat_ms: 100
    rpdo_timeout_ms: 20
  - node_id: 5
    eds: flexjoint_cia402_sim.eds
    identity: {vendor_id: 0x464A5349, product_code: 0x00000402, revision: 0x00010000}
    rated_torque_mNm: 500
    heartbeat_ms: 100
    rpdo_timeout_ms: 20
  - node_id: 6
    eds: flexjoint_cia402_sim.eds
    identity: {vendor_id: 0x464A5349, product_code: 0x00000402, revision: 0x00010000}
    rated_torque_mNm: 500
    heartbeat_ms: 100
    rpdo_timeout_ms: 20
  - node_id: 7
    eds: flexjoint_cia402_sim.eds
    identity: {vendor_id: 0x464A5349, product_code: 0x00000402, revision: 0x00010000}
    rated_torque_mNm: 500
    heartbeat_ms: 100
    rpdo_timeout_ms: 20
