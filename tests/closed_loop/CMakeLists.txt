fj_add_test(fj_closed_loop closed_loop SOURCES lyapunov_run_test.cpp plant_energy_test.cpp firmware_path_test.cpp
            streamed_run_test.cpp cia402_run_test.cpp
            determinism_test.cpp float_path_test.cpp plant_friction_test.cpp
            friction_compensation_test.cpp LIBS fj_sim)
target_compile_definitions(fj_closed_loop PRIVATE
  FJ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")
fj_add_test(fj_closed_loop_observer closed_loop SOURCES momentum_observer_test.cpp LIBS fj_sim fj_sim_chains)
target_compile_definitions(fj_closed_loop_observer PRIVATE
  FJ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")
# The link encoders on CAN FD frames on the serialised simulated bus (fj-sim).
add_test(NAME fj_sim_can_fd COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/can_fd_test.py
                                    $<TARGET_FILE:fj-sim> ${PROJECT_SOURCE_DIR}/host_sim/scenarios)
set_tests_properties(fj_sim_can_fd PROPERTIES LABELS closed_loop TIMEOUT 300)
add_test(NAME fj_sim_float_rerun COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fj_sim_float_rerun_test.sh $<TARGET_FILE:fj-sim>)
set_tests_properties(fj_sim_float_rerun PROPERTIES LABELS closed_loop)
fj_tier_needs(closed_loop fj-sim)
fj_add_test(fj_closed_loop_interaction closed_loop SOURCES interaction_test.cpp LIBS fj_sim fj_sim_chains)
target_compile_definitions(fj_closed_loop_interaction PRIVATE
  FJ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")
fj_add_test(fj_closed_loop_delay closed_loop SOURCES delay_compensation_test.cpp LIBS fj_sim fj_sim_chains)
target_compile_definitions(fj_closed_loop_delay PRIVATE
  FJ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")
fj_add_test(fj_closed_loop_resume closed_loop SOURCES resume_after_loss_test.cpp LIBS fj_sim)
target_compile_definitions(fj_closed_loop_resume PRIVATE
  FJ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")
fj_add_test(fj_closed_loop_impedance closed_loop SOURCES joint_impedance_test.cpp hand_guiding_test.cpp
            LIBS fj_sim fj_sim_chains)
target_compile_definitions(fj_closed_loop_impedance PRIVATE FJ_ROBOT_DIR="${PROJECT_SOURCE_DIR}/host_sim/robots"
  FJ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")
# The iiwa's static stiffness under the joint impedance law (docs/interaction.md); by name only.
add_executable(fj_impedance_iiwa EXCLUDE_FROM_ALL joint_impedance_iiwa_main.cpp)
target_link_libraries(fj_impedance_iiwa PRIVATE fj_core fj_sim fj_warnings)
# fj-collision replays fj-sim's logs: its events against the loop's monitor, free space, bad input.
if(TARGET fj-collision)
  add_test(NAME fj_collision_cli COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fj_collision_test.py
                                         $<TARGET_FILE:fj-sim> $<TARGET_FILE:fj-collision>
                                         ${PROJECT_SOURCE_DIR}/host_sim/scenarios ${PROJECT_SOURCE_DIR}/host_sim/robots)
  set_tests_properties(fj_collision_cli PROPERTIES LABELS closed_loop TIMEOUT 120)
  fj_tier_needs(closed_loop fj-collision)
endif()
