# Hardware-in-the-loop tests (label `hil`): fj-plant and fj-controller on vcan0, through
# toolchain/with-vcan (directly on a host with vcan0, else in one User-Mode Linux guest boot).
#  - hil_runs: the runs themselves (hil_runs.sh: clean with a candump recording, silence,
#    drive reboot, drop rate, a malformed cansend frame); fails only when a tool fails. A ctest
#    fixture: every check below needs it and is SKIPPED (77) when its run is missing.
#  - hil_<check>: check_hil.py on the host, one check each (tracking against fj-sim's firmware
#    path of the same scenario file, no loss without injection, silence -> SafeStop 200,
#    reboot -> Fault then Run, drops counted, the malformed frame rejected, fj-replay of the log,
#    added latency still tracks as fj-sim with that latency, an encoder glitch -> SafeStop 202,
#    SIGINT -> clean exit with the drives idle).
if(NOT TARGET fj-controller)
  return()
endif()
set(FJ_WITH_VCAN ${PROJECT_SOURCE_DIR}/toolchain/with-vcan)
set(FJ_SYSTEM_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with python3-can and python3-canmatrix")
set(fj_hil_runs ${CMAKE_CURRENT_BINARY_DIR}/runs)

set(fj_hil_guest_option)
if(FJ_SANITIZE)
  set(fj_hil_guest_option --no-guest
      "AddressSanitizer cannot map its shadow memory inside User-Mode Linux")
endif()
add_test(NAME hil_runs
  COMMAND ${FJ_WITH_VCAN} ${fj_hil_guest_option} --
          ${CMAKE_CURRENT_SOURCE_DIR}/hil_runs.sh $<TARGET_FILE_DIR:fj-controller>
          ${PROJECT_SOURCE_DIR}/host_sim/scenarios ${fj_hil_runs})
set_tests_properties(hil_runs PROPERTIES LABELS hil TIMEOUT 420 SKIP_RETURN_CODE 77
                     FIXTURES_SETUP fj_hil_runs)

foreach(check tracking no_loss silence reboot drop malformed replay latency glitch sigint)
  add_test(NAME hil_${check}
    COMMAND ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_hil.py --runs ${fj_hil_runs}
            --check ${check} --fj-sim $<TARGET_FILE:fj-sim> --fj-replay $<TARGET_FILE:fj-replay>)
  set_tests_properties(hil_${check} PROPERTIES LABELS hil TIMEOUT 120 SKIP_RETURN_CODE 77
                       FIXTURES_REQUIRED fj_hil_runs)
endforeach()
