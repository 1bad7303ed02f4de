fj_add_test(fj_unit_model unit SOURCES model_properties_test.cpp serial_chain_test.cpp
            regressor_products_test.cpp)
fj_add_test(fj_unit_trajectory unit SOURCES trajectory_test.cpp jet_test.cpp sin_cos_test.cpp math_checks_test.cpp streamed_reference_test.cpp
  run_time_test.cpp fourier_series_test.cpp
  waypoint_assembler_test.cpp)
fj_add_test(fj_unit_controller unit SOURCES controller_config_test.cpp controller_no_heap_test.cpp
            k_state_test.cpp lyapunov_identity_test.cpp friction_law_test.cpp LIBS fj_sim)
fj_add_test(fj_unit_scenario unit SOURCES scenario_test.cpp friction_scenario_test.cpp LIBS fj_sim)
target_compile_definitions(fj_unit_scenario PRIVATE
  FJ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")
fj_add_test(fj_unit_observer unit SOURCES momentum_observer_unit_test.cpp LIBS fj_sim)
target_compile_definitions(fj_unit_observer PRIVATE
  FJ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")

add_test(NAME fj_sim_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fj_sim_cli_test.sh $<TARGET_FILE:fj-sim>)
set_tests_properties(fj_sim_cli PROPERTIES LABELS unit)
fj_tier_needs(unit fj-sim)
fj_add_test(fj_unit_interaction unit SOURCES interaction_monitor_unit_test.cpp LIBS fj_sim)
target_compile_definitions(fj_unit_interaction PRIVATE
  FJ_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/host_sim/scenarios")
fj_add_test(fj_unit_delay_predictor unit SOURCES delay_predictor_test.cpp LIBS fj_sim)
