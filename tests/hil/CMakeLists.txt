# Hardware-in-the-loop tests (label `hil`): fj-hil runs fj-plant and fj-controller on vcan0,
# through toolchain/with-vcan (directly on a host with vcan0, else in one QEMU guest boot).
#  - hil_runs: the runs themselves (hil_runs.sh: lockstep paper-case1 twice, paper-case2, a
#    10 kHz paper-case1, one run per fault; two real-time runs); fails only when a run could not
#    be made. A ctest fixture: every check below needs it and is SKIPPED (77) when its run is
#    missing.
#  - hil_<check>: check_hil.py on the host, one check each. Lockstep: the run equals fj-sim's
#    firmware path on the same scenario file at every tick (<= 1e-9 rad), with the same frame
#    counts, or stops on the same tick with the same fault; two runs are byte-identical; SIGINT
#    leaves the drives idle. Real time: what the machine's speed cannot change (Run reached,
#    counters add up, a long silence stops the loop, the drives left idle).
if(NOT TARGET fj-hil)
  return()
endif()
# The lockstep frames' codecs and layout check (label unit: no bus needed).
fj_add_test(fj_hil_lockstep unit SOURCES lockstep_codec_test.cpp LIBS fj_hil)
# The soak's host-side parts: random fault expansion, operator policy, their scenario keys, the
# streamed trace against the in-memory one (label unit: no bus needed).
fj_add_test(fj_hil_soak_parts unit SOURCES soak_parts_test.cpp LIBS fj_sim)
add_test(NAME fj_hil_tools_every_law
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/every_law_test.sh $<TARGET_FILE:fj-controller> $<TARGET_FILE:fj-plant>)
# Label hil (the HIL tools' tier) though it needs no bus: so that host-asan's unit build does not
# compile fj-controller.
set_tests_properties(fj_hil_tools_every_law PROPERTIES LABELS hil TIMEOUT 120)
set(FJ_WITH_VCAN ${PROJECT_SOURCE_DIR}/toolchain/with-vcan)
set(FJ_SYSTEM_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with python3-can and python3-canmatrix")
set(fj_hil_runs ${CMAKE_CURRENT_BINARY_DIR}/runs)
# The lockstep soak at a small size (tools/bench/hil_soak.sh; its fj-hil run is made in
# hil_runs' boot): 3 s of paper-case1 with a random fault every 0.4-0.6 s (seed 5: two drive
# reboots, one loss burst, two garbage-frame bursts, and the loop back in Run at the end).
set(fj_hil_soak_args --out ${fj_hil_runs}/soak --duration 3 --interval 0.4,0.6 --seed 5)

# The CiA 402 candump (hil_cia402_candump, below) is captured in the same guest boot.
set(fj_cia402_candump_args --fj-hil $<TARGET_FILE:fj-hil> --scenarios ${PROJECT_SOURCE_DIR}/host_sim/scenarios
    --with-vcan ${FJ_WITH_VCAN} --capture ${PROJECT_SOURCE_DIR}/tests/socketcan/candump_capture.sh
    --decoder ${PROJECT_SOURCE_DIR}/tools/decode_candump.py --dbc-dir ${PROJECT_SOURCE_DIR}/docs/can
    --workdir ${CMAKE_CURRENT_BINARY_DIR}/cia402_candump)
# vcan0..vcan3: the four-bus run (iiwa14-four-buses) puts one bus on each.
add_test(NAME hil_runs
  COMMAND ${FJ_WITH_VCAN} --iface vcan0 --iface vcan1 --iface vcan2 --iface vcan3 --
          ${CMAKE_CURRENT_SOURCE_DIR}/hil_runs.sh $<TARGET_FILE_DIR:fj-hil>
          ${PROJECT_SOURCE_DIR}/host_sim/scenarios ${fj_hil_runs}
          ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cia402_candump_test.py ${fj_cia402_candump_args}
          --phase capture)
fj_tier_needs(hil fj-hil fj-plant fj-controller fj-sim)
# TIMEOUT guards against a hang only (every lockstep wait has its own 2 s limit): measured 420 s
# idle and 844 s beside the host-asan build on 2 cores, so it has ample room.
# FJ_GUEST_STAGE (toolchain/guest-init): the three tools every run executes, paged from the
# guest's RAM rather than over 9p.
set_tests_properties(hil_runs PROPERTIES LABELS hil TIMEOUT 2400 SKIP_RETURN_CODE 77
                     FIXTURES_SETUP fj_hil_runs
                     ENVIRONMENT "FJ_GUEST_STAGE=$<TARGET_FILE:fj-hil>:$<TARGET_FILE:fj-plant>:$<TARGET_FILE:fj-controller>")

foreach(check case1 repeat case2 cia402 cia402_stored streamed canfd 10khz silence reboot glitch malformed drop latency sigint
              dead_plant dead_controller realtime_clean realtime_silence
              iiwa14_torque_feedback iiwa14_four_buses case2_adaptive_passivity
              iiwa14_four_buses_predict iiwa14_cia402)
  add_test(NAME hil_${check}
    COMMAND ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_hil.py --runs ${fj_hil_runs}
            --check ${check} --fj-sim $<TARGET_FILE:fj-sim>)
  set_tests_properties(hil_${check} PROPERTIES LABELS hil TIMEOUT 120 SKIP_RETURN_CODE 77
                       FIXTURES_REQUIRED fj_hil_runs)
endforeach()

add_test(NAME hil_soak
  COMMAND ${PROJECT_SOURCE_DIR}/tools/bench/hil_soak.sh --phase check --bin $<TARGET_FILE_DIR:fj-hil> ${fj_hil_soak_args})
set_tests_properties(hil_soak PROPERTIES LABELS hil TIMEOUT 120 SKIP_RETURN_CODE 77 FIXTURES_REQUIRED fj_hil_runs)

# fj-replay end to end (no bus needed; label hil, the HIL tools' tier, so that host-asan's unit
# build does not compile fj-replay): a candump -L log written from the DBC through the loop.
add_test(NAME fj_replay_log
  COMMAND ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/replay_test.py
          --fj-replay $<TARGET_FILE:fj-replay> --dbc ${PROJECT_SOURCE_DIR}/docs/can/flexjoint.dbc
          --cia402-dbc ${PROJECT_SOURCE_DIR}/docs/can/cia402.dbc
          --workdir ${CMAKE_CURRENT_BINARY_DIR}/replay)
set_tests_properties(fj_replay_log PROPERTIES LABELS hil TIMEOUT 120 SKIP_RETURN_CODE 77)
# A candump of a CiA 402 lockstep run over vcan0 (captured in hil_runs' boot), decoded by the
# DBCs (canmatrix) on the host, checked for the protocol's sequence (NMT start, SYNC, the state
# machine's walk, torques within rating).
add_test(NAME hil_cia402_candump
  COMMAND ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cia402_candump_test.py ${fj_cia402_candump_args}
          --phase check)
set_tests_properties(hil_cia402_candump PROPERTIES LABELS hil TIMEOUT 300 SKIP_RETURN_CODE 77
                     FIXTURES_REQUIRED fj_hil_runs)
fj_tier_needs(hil fj-replay)
