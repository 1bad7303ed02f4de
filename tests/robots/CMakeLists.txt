# Serial arms from a URDF: the loader's checks, and the generic model against MuJoCo
# (Debian's libmujoco-dev), the independent engine: M, C q' + g, the base-parameter regressor,
# fj-dynamics' output, and an open-loop run of the elastic plant.
# (find_library, not Debian's mujocoConfig.cmake, whose target names an include directory,
# /usr/include/libqhull_r, that libmujoco-dev does not ship.)
find_library(FJ_MUJOCO_LIBRARY NAMES mujoco)
find_path(FJ_MUJOCO_INCLUDE mujoco/mujoco.h)
fj_add_test(fj_robots_urdf unit SOURCES urdf_chain_test.cpp physical_consistency_test.cpp LIBS fj_robots)
set(fj_robot_tests fj_robots_urdf fj_robots_closed_loop)
if(FJ_MUJOCO_LIBRARY AND FJ_MUJOCO_INCLUDE)
  fj_add_test(fj_robots_mujoco unit SOURCES mujoco_crosscheck_test.cpp mujoco_elastic_plant_test.cpp
              mujoco_friction_test.cpp
              LIBS fj_robots ${FJ_MUJOCO_LIBRARY})
  target_include_directories(fj_robots_mujoco SYSTEM PRIVATE ${FJ_MUJOCO_INCLUDE})
  list(APPEND fj_robot_tests fj_robots_mujoco)
else()
  fj_missing_package(MuJoCo libmujoco-dev unit "the MuJoCo cross-checks (fj_robots_mujoco)")
endif()
# Every core controller on the 7-joint arm (closed_loop_run.hpp is the baselines' harness).
fj_add_test(fj_robots_closed_loop closed_loop SOURCES seven_joint_closed_loop_test.cpp LIBS fj_robots)
target_include_directories(fj_robots_closed_loop PRIVATE ${PROJECT_SOURCE_DIR}/tests/baselines)
foreach(t ${fj_robot_tests})
  target_compile_definitions(${t} PRIVATE FJ_ROBOT_DIR="${PROJECT_SOURCE_DIR}/host_sim/robots"
                                          FJ_DYNAMICS_BIN="$<TARGET_FILE:fj-dynamics>"
                                          FJ_CHAIN_HEADER_BIN="$<TARGET_FILE:fj-chain-header>"
                                          FJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # GCC 12 reports a false -Wrestrict inside std::string's operator+ (GCC bug 105329).
  target_compile_options(${t} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
endforeach()
fj_tier_needs(unit fj-dynamics fj-chain-header)
# fj-chain-codegen's closed forms against SerialChain, in closed_loop (release only): under ASan
# -Og the recording on the Expr scalar costs 185 s of compile in chain_codegen_test.cpp and the
# iiwa's header 47 s (measured, g++ -Og -g), against 11 s and 1.6 s at -O2.
fj_add_test(fj_robots_codegen closed_loop SOURCES chain_codegen_test.cpp LIBS fj_chain_codegen)
fj_add_test(fj_robots_codegen_iiwa closed_loop SOURCES chain_codegen_iiwa_test.cpp)
foreach(t fj_robots_codegen fj_robots_codegen_iiwa)
  target_compile_definitions(${t} PRIVATE FJ_CHAIN_CODEGEN_BIN="$<TARGET_FILE:fj-chain-codegen>"
                                          FJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${t} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
endforeach()
fj_tier_needs(closed_loop fj-chain-codegen)
# fj-excite on the 3-joint arm: limits, rest, condition number, the fragment in a scenario
# (NLopt missing: no fj-excite, named by the failing test setup.missing.NLopt).
if(TARGET fj-excite)
  fj_add_test(fj_robots_excite unit SOURCES fj_excite_test.cpp LIBS fj_sim yaml-cpp)
  target_compile_definitions(fj_robots_excite PRIVATE FJ_ROBOT_DIR="${PROJECT_SOURCE_DIR}/host_sim/robots"
                                                      FJ_EXCITE_BIN="$<TARGET_FILE:fj-excite>"
                                                      FJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(fj_robots_excite PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
  fj_tier_needs(unit fj-excite)
endif()
string(REPLACE ";" "," fj_built_dofs "${FJ_SERIAL_CHAIN_DOFS}")
add_test(NAME fj_sim_robots COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fj_sim_robot_test.sh $<TARGET_FILE:fj-sim>
                                    ${PROJECT_SOURCE_DIR}/host_sim/robots ${fj_built_dofs})
set_tests_properties(fj_sim_robots PROPERTIES LABELS closed_loop)
fj_tier_needs(closed_loop fj-sim)
# The 7-joint arm on the firmware path over four CAN buses against one.
add_test(NAME fj_sim_multi_bus COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/multi_bus_test.py
                                       $<TARGET_FILE:fj-sim> ${PROJECT_SOURCE_DIR}/host_sim/scenarios)
set_tests_properties(fj_sim_multi_bus PROPERTIES LABELS closed_loop TIMEOUT 600)
