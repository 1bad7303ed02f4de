# The controller comparison: fj-sim --controller and the scenarios of
# every controller, and fj-sweep's sharding.
fj_add_test(fj_comparison unit SOURCES controller_scenario_test.cpp sweep_friction_test.cpp LIBS fj_sim)
fj_add_test(fj_lossy_bus closed_loop SOURCES lossy_bus_test.cpp LIBS fj_sim)
target_compile_definitions(fj_lossy_bus PRIVATE
  FJ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")
target_compile_definitions(fj_comparison PRIVATE
  FJ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")

# Every shipped scenario runs 1 s through fj-sim and writes its summary. The two-link and
# one-link ones are unit tests (host-asan runs them under the sanitizers); those on a serial arm
# from a URDF are closed_loop tests, run in host-release, because host-asan builds fj-sim with no
# serial-chain runner (CMakePresets.json: they were 150 s of its compile). Where this build's
# fj-sim lacks the arm's joint count, run_scenario.cmake says SKIPPED and why: a skip in a build
# whose fj-sim runs no chain at all (FJ_SERIAL_CHAIN_DOFS empty, as host-asan), a failure in one
# that runs chains (a shipped arm it cannot run).
file(GLOB fj_shipped_scenarios CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/host_sim/scenarios/*.yaml)
foreach(file ${fj_shipped_scenarios})
  get_filename_component(name ${file} NAME_WE)
  file(STRINGS ${file} chain_model REGEX "^  type: serial_chain")
  set(label unit)
  if(chain_model)
    set(label closed_loop)
  endif()
  add_test(NAME fj_sim_scenario_${name}
           COMMAND ${CMAKE_COMMAND} -DFJ_SIM=$<TARGET_FILE:fj-sim> -DSCENARIO=${file}
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/scenario_runs/${name}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_scenario.cmake)
  if(chain_model AND FJ_SERIAL_CHAIN_DOFS STREQUAL "")
    set(verdict SKIP_REGULAR_EXPRESSION)
  else()
    set(verdict FAIL_REGULAR_EXPRESSION)
  endif()
  set_tests_properties(fj_sim_scenario_${name} PROPERTIES LABELS ${label} ${verdict} "SKIPPED:")
endforeach()
fj_tier_needs(closed_loop fj-sim)

add_test(NAME fj_sweep_sharding
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_sharding_test.sh $<TARGET_FILE:fj-sweep>)
set_tests_properties(fj_sweep_sharding PROPERTIES LABELS unit)
fj_tier_needs(unit fj-sim fj-sweep)

add_test(NAME fj_sim_controller_option
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fj_sim_controller_test.sh $<TARGET_FILE:fj-sim>)
set_tests_properties(fj_sim_controller_option PROPERTIES LABELS unit)

# The sweep as a real Slurm job array on a single-node cluster the test starts (needs root).
add_test(NAME fj_sweep_slurm_array
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.sh $<TARGET_FILE:fj-sweep>)
set_tests_properties(fj_sweep_slurm_array PROPERTIES LABELS cluster SKIP_RETURN_CODE 77
                     RUN_SERIAL TRUE TIMEOUT 600)
fj_tier_needs(cluster fj-sweep)

# fj-sweep with the collision monitor on the iiwa (closed_loop: the serial chain runs in
# host-release only): no event in free space at generous thresholds, events below the measured
# residual, the rows without the monitor unchanged, bad thresholds exit 2.
add_test(NAME fj_sweep_interaction
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sweep_interaction_test.py $<TARGET_FILE:fj-sweep>)
set_tests_properties(fj_sweep_interaction PROPERTIES LABELS closed_loop TIMEOUT 120)
fj_tier_needs(closed_loop fj-sweep)
