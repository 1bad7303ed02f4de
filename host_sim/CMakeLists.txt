# Host simulator: plant, scenarios, runner and the command-line tools. May use the heap.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

# Serial arms from a URDF: the urdfdom loader, base parameters, fj-dynamics.
find_package(urdfdom REQUIRED)
add_library(fj_robots STATIC src/robots/urdf_chain.cpp)
target_include_directories(fj_robots PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fj_robots PUBLIC fj_core urdfdom::urdfdom_model PRIVATE fj_warnings)
# The joint counts fj-dynamics (and fj-sim's static motor positions) take a URDF of: every one
# by default. host-asan keeps 3 and 7, the shipped arms its tests load (CMakePresets.json): each
# count is about 5 s of its compile. Another count then fails with a message naming this option.
set(FJ_URDF_TOOL_DOFS "1;2;3;4;5;6;7" CACHE STRING "Joint counts (1 to 7) fj-dynamics reads URDFs of")
set(fj_urdf_dofs_mask 0)
foreach(n ${FJ_URDF_TOOL_DOFS})
  if(NOT n MATCHES "^[1-7]$")
    message(FATAL_ERROR "FJ_URDF_TOOL_DOFS: '${n}' is not a joint count of 1 to 7")
  endif()
  math(EXPR fj_urdf_dofs_mask "${fj_urdf_dofs_mask} | (1 << ${n})")
endforeach()
if(fj_urdf_dofs_mask EQUAL 0)
  message(FATAL_ERROR "FJ_URDF_TOOL_DOFS: name at least one joint count of 1 to 7")
endif()
target_compile_definitions(fj_robots PUBLIC FJ_WITH_CHAIN_DOFS_MASK=${fj_urdf_dofs_mask})
add_executable(fj-dynamics src/fj_dynamics_main.cpp)
target_link_libraries(fj-dynamics PRIVATE fj_robots CLI11::CLI11 nlohmann_json::nlohmann_json fj_warnings)
# The fixed-size model of a URDF as a header of constants, for target images (firmware/include/fj/robots/).
add_executable(fj-chain-header src/fj_chain_header_main.cpp)
target_link_libraries(fj-chain-header PRIVATE fj_robots CLI11::CLI11 fj_warnings)
# A URDF arm's M, C q' and g as straight-line C++ (fj/sim/robots/chain_codegen.hpp).
add_library(fj_chain_codegen STATIC src/robots/chain_codegen.cpp)
target_link_libraries(fj_chain_codegen PUBLIC fj_robots PRIVATE fj_warnings)
add_executable(fj-chain-codegen src/fj_chain_codegen_main.cpp)
target_link_libraries(fj-chain-codegen PRIVATE fj_chain_codegen CLI11::CLI11 fj_warnings)
# Excitation trajectories for identification (docs/identification.md): NLopt's COBYLA.
find_package(NLopt QUIET)
if(NLopt_FOUND)
  add_executable(fj-excite src/fj_excite_main.cpp)
  target_link_libraries(fj-excite PRIVATE fj_robots NLopt::nlopt CLI11::CLI11 nlohmann_json::nlohmann_json fj_warnings)
else()
  fj_missing_package(NLopt libnlopt-dev unit "fj-excite and its tests")
endif()

# The runner on serial chains: one translation unit per joint count, so they build in parallel.
# FJ_SERIAL_CHAIN_DOFS picks the counts fj-sim runs: by default those of the shipped arms (3 and
# 7 joints). Each further count costs about 40 s of compile (runner_chain_N.cpp at -O2, measured
# 2026-12-21), so a user adds the count of their arm; fj-sim names this option when a URDF's
# joint count is not built. host-asan sets it empty (CMakePresets.json): the runner template is
# sanitized there on the one- and two-link arms, the chain model by the unit tests, and the chain
# runners, 150 s of its compile, are left to host-release. fj-dynamics and fj-chain-header
# instantiate the model for every count 1..7; the unit tests check chains of 1, 2, 3 and 7 joints.
set(FJ_SERIAL_CHAIN_DOFS "3;7" CACHE STRING "Joint counts (1 to 7) that fj-sim runs serial chains for")
set(fj_chain_runners "")
set(FJ_CHAIN_DECLS "")
set(FJ_CHAIN_CASES "")
foreach(n ${FJ_SERIAL_CHAIN_DOFS})
  if(NOT n MATCHES "^[1-7]$")
    message(FATAL_ERROR "FJ_SERIAL_CHAIN_DOFS: '${n}' is not a joint count of 1 to 7")
  endif()
  set(FJ_CHAIN_DOF ${n})
  configure_file(src/runner_chain.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/runner_chain_${n}.cpp @ONLY)
  list(APPEND fj_chain_runners ${CMAKE_CURRENT_BINARY_DIR}/runner_chain_${n}.cpp)
  string(APPEND FJ_CHAIN_DECLS "RunResult simulate_chain_${n}(const Scenario& sc, const ProgressFn& progress);\n")
  string(APPEND FJ_CHAIN_CASES "    case ${n}:\n      return simulate_chain_${n}(sc, progress);\n")
endforeach()
string(REPLACE ";" ", " FJ_SERIAL_CHAIN_DOFS_TEXT "${FJ_SERIAL_CHAIN_DOFS}")
set(FJ_SERIAL_CHAIN_DOFS_PREFIX "${FJ_SERIAL_CHAIN_DOFS};")  # the error's suggestion: these plus N
if(FJ_SERIAL_CHAIN_DOFS_TEXT STREQUAL "")
  set(FJ_SERIAL_CHAIN_DOFS_TEXT "none")
  set(FJ_SERIAL_CHAIN_DOFS_PREFIX "")
endif()
configure_file(src/runner_chain_dispatch.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/runner_chain_dispatch.cpp @ONLY)
# FJ_SIM_ONE_LINK_AND_FLOAT: fj-sim's runners of the one-link arm and of the two-link arm in float
# (every law on both paths each: 31 s of compile each under ASan). host-asan, whose tests run
# neither, turns them off; fj-sim then refuses such a scenario by name.
option(FJ_SIM_ONE_LINK_AND_FLOAT "fj-sim runs the one-link arm and --scalar float" ON)
add_library(fj_sim STATIC src/scenario.cpp src/scenario_model.cpp src/runner.cpp src/runner_two_link.cpp)
if(FJ_SIM_ONE_LINK_AND_FLOAT)
  target_sources(fj_sim PRIVATE src/runner_two_link_float.cpp src/runner_one_link.cpp)
else()
  target_compile_definitions(fj_sim PRIVATE FJ_SIM_WITHOUT_ONE_LINK_AND_FLOAT=1)
endif()
target_include_directories(fj_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(fj_sim PUBLIC fj_core fj_odrive fj_cia402 fj_robots yaml-cpp nlohmann_json::nlohmann_json PRIVATE fj_warnings)
target_compile_definitions(fj_sim PRIVATE FJ_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios"
                                          FJ_ROBOT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/robots"
                                          FJ_DRIVES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/drives")
# Only the tools that run serial chains link these (fj/sim/serial_chains.hpp).
add_library(fj_sim_chains STATIC ${CMAKE_CURRENT_BINARY_DIR}/runner_chain_dispatch.cpp ${fj_chain_runners})
target_include_directories(fj_sim_chains PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(fj_sim_chains PUBLIC fj_sim PRIVATE fj_warnings)

add_executable(fj-sim src/fj_sim_main.cpp)
target_link_libraries(fj-sim PRIVATE fj_sim fj_sim_chains CLI11::CLI11 fj_warnings)
# Simulated hardware: CAN bus, drives, link encoders, the lockstep rig.
target_sources(fj_sim PRIVATE src/sim_can_bus.cpp src/sim_drive.cpp src/sim_cia402_drive.cpp src/sim_link_encoder.cpp
                              src/hardware_rig.cpp)
# Hardware in the loop on SocketCAN: fj-controller, fj-plant, fj-replay.
if(TARGET fj_socketcan)
  add_library(fj_hil STATIC src/hil/realtime_clock.cpp src/hil/stop_signal.cpp src/hil/candump_log.cpp
                     src/hil/lockstep.cpp)
  target_link_libraries(fj_hil PUBLIC fj_sim fj_socketcan PRIVATE fj_warnings)
  # The HIL tools run every law of fj-sim on the arms fj-sim runs: the hand-written ones and the
  # serial chains of FJ_SERIAL_CHAIN_DOFS (hil/scenario_controller.hpp reads the mask).
  set(fj_hil_chain_mask 0)
  foreach(n ${FJ_SERIAL_CHAIN_DOFS})
    math(EXPR fj_hil_chain_mask "${fj_hil_chain_mask} | (1 << ${n})")
  endforeach()
  target_compile_definitions(fj_hil PUBLIC FJ_HIL_CHAIN_DOFS_MASK=${fj_hil_chain_mask})
  # fj-controller and fj-replay run every law on every arm (9 laws x the one- and two-link arms
  # and the chains: 36 instantiations of the firmware loop with FJ_SERIAL_CHAIN_DOFS 3;7). One
  # translation unit holds both tools (src/loop_tools.cpp), so each instantiation compiles once:
  # 120 CPU-s at -O2, against 115 s (fj-controller) + 121 s (fj-replay) as two units; with the
  # paper's two laws on the two hand-written arms, fj-controller's unit took 21 s (2026-12-25).
  add_library(fj_loop_tools OBJECT src/loop_tools.cpp)
  target_include_directories(fj_loop_tools PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(fj_loop_tools PRIVATE fj_hil CLI11::CLI11 fj_warnings)
  add_executable(fj-controller src/hil/fj_controller_entry.cpp $<TARGET_OBJECTS:fj_loop_tools>)
  target_include_directories(fj-controller PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(fj-controller PRIVATE fj_hil CLI11::CLI11 fj_warnings)
  add_executable(fj-plant src/fj_plant_main.cpp)
  target_link_libraries(fj-plant PRIVATE fj_hil CLI11::CLI11 fj_warnings)
  add_executable(fj-hil src/fj_hil_main.cpp)
  target_link_libraries(fj-hil PRIVATE fj_hil CLI11::CLI11 fj_warnings)
  add_executable(fj-replay src/hil/fj_replay_entry.cpp $<TARGET_OBJECTS:fj_loop_tools>)
  target_include_directories(fj-replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(fj-replay PRIVATE fj_hil CLI11::CLI11 fj_warnings)
  # A host streaming the reference (waypoint frames from a CSV; docs/can/protocol.md).
  add_executable(fj-stream src/fj_stream_main.cpp)
  target_link_libraries(fj-stream PRIVATE fj_hil CLI11::CLI11 fj_warnings)
endif()
# Loop jitter on the host, measured as cyclictest does (tools/bench/).
add_executable(fj-jitter src/fj_jitter_main.cpp)
target_link_libraries(fj-jitter PRIVATE fj_sim CLI11::CLI11 fj_warnings)
# The controller comparison: Monte Carlo trials over mismatch and hardware.
target_sources(fj_sim PRIVATE src/sweep.cpp)
add_executable(fj-sweep src/fj_sweep_main.cpp)
target_link_libraries(fj-sweep PRIVATE fj_sim fj_sim_chains CLI11::CLI11 fj_warnings)

# Identification from a position log: fj-identify and the library its tests call
# (docs/identification.md). Ceres fits the consistent inertials; tinyxml (urdfdom's XML parser)
# writes the URDF.
find_package(Ceres QUIET)
if(Ceres_FOUND)
  find_library(FJ_TINYXML_LIBRARY NAMES tinyxml REQUIRED)
  add_library(fj_identify STATIC src/identify/log.cpp src/identify/filter.cpp src/identify/identify.cpp
                                 src/identify/consistent_fit.cpp src/identify/output.cpp)
  target_include_directories(fj_identify PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(fj_identify PUBLIC fj_robots nlohmann_json::nlohmann_json
                        PRIVATE Ceres::ceres yaml-cpp ${FJ_TINYXML_LIBRARY} fj_warnings)
  # fj-identify --candump: the candump -L reader of fj_hil (SocketCAN hosts).
  if(TARGET fj_hil)
    target_sources(fj_identify PRIVATE src/identify/candump.cpp)
    target_link_libraries(fj_identify PRIVATE fj_hil)
    target_compile_definitions(fj_identify PUBLIC FJ_IDENTIFY_CANDUMP=1)
  endif()
  add_executable(fj-identify src/fj_identify_main.cpp)
  target_link_libraries(fj-identify PRIVATE fj_identify CLI11::CLI11 fj_warnings)
else()
  fj_missing_package(Ceres libceres-dev closed_loop "fj-identify and its tests")
endif()

# CANopen EDS files (CiA 306) read with libinih: fj-canopen-config (docs/drives.md) and its tests.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(INIH QUIET IMPORTED_TARGET inih)
endif()
if(INIH_FOUND)
  add_library(fj_canopen_eds STATIC src/canopen/eds.cpp src/canopen/bus_config.cpp)
  target_include_directories(fj_canopen_eds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(fj_canopen_eds PUBLIC fj_core fj_cia402 PRIVATE PkgConfig::INIH yaml-cpp fj_warnings)
  add_executable(fj-canopen-config src/fj_canopen_config_main.cpp)
  target_link_libraries(fj-canopen-config PRIVATE fj_canopen_eds nlohmann_json::nlohmann_json CLI11::CLI11 fj_warnings)
  # A scenario's hardware.cia402_boot_bus: fj-sim and the HIL tools boot from the bus file's EDS.
  target_link_libraries(fj_sim PUBLIC fj_canopen_eds)
else()
  fj_missing_package(libinih libinih-dev unit "fj-canopen-config and its tests")
  target_sources(fj_sim PRIVATE src/canopen/bus_config_without_eds.cpp)
endif()

# Every command-line tool (`make build`, `make demo`). The host-release build preset, which make
# test uses, builds the targets of the tiers that preset tests and fj-jitter (which no test
# runs, so that make test compiles it); fj-dynamics, fj-chain-header and fj-stream it leaves to
# host-asan, which builds and tests them (CMakePresets.json; 47 s of compile at -O2).
set(fj_tools fj-dynamics fj-chain-header fj-chain-codegen fj-sim fj-jitter fj-sweep)
# fj-collision: the momentum observer offline on a log of fj-identify's columns (its reader).
if(TARGET fj_identify)
  add_executable(fj-collision src/fj_collision_main.cpp)
  target_link_libraries(fj-collision PRIVATE fj_identify fj_sim CLI11::CLI11 nlohmann_json::nlohmann_json fj_warnings)
endif()
foreach(t fj-identify fj-excite fj-canopen-config fj-collision)
  if(TARGET ${t})
    list(APPEND fj_tools ${t})
  endif()
endforeach()
if(TARGET fj-controller)
  list(APPEND fj_tools fj-controller fj-plant fj-hil fj-replay fj-stream)
endif()
add_custom_target(fj_tools DEPENDS ${fj_tools})
