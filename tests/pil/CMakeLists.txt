# Target images and their tests (bare-metal presets cortex-m4f and cortex-m7 only):
#   fj-pil-paper-caseN   closed loop: FirmwareLoop (controller, CANSimple) in the SysTick tick; the
#                        simulated drives, link encoders and plant in the background, on an
#                        in-memory CAN bus
#   fj-ctrl-paper-caseN  controller image: the tick alone, for the footprint/stack budgets
#   fj-board-selftest, fj-board-fault   the board port's own checks
# Every test runs QEMU or the binutils on the linked image; a test whose tool is missing exits
# 77 and ctest reports it as skipped with the reason.
find_program(FJ_QEMU_SYSTEM_ARM qemu-system-arm)
find_program(FJ_ARM_NM arm-none-eabi-nm)
find_program(FJ_ARM_OBJDUMP arm-none-eabi-objdump)
find_program(FJ_ARM_SIZE arm-none-eabi-size)
set(FJ_PYTHON /usr/bin/python3 CACHE FILEPATH "Debian's python3 (sees python3-yaml)")
# The host fj-sim (double) that the matches_host tests compare the images with: host-release's,
# a build tree of its own (make test builds the host presets first). Passed to run_pil.py as
# --fj-sim; a missing one fails those tests, it does not skip them.
set(FJ_HOST_SIM ${CMAKE_SOURCE_DIR}/build/host-release/host_sim/fj-sim CACHE FILEPATH
    "Host fj-sim (double) that the PIL runs are compared with (host-release's)")
set(FJ_PIL_DURATION_S 3 CACHE STRING "Simulated seconds per PIL run")
set(FJ_PIL_TRACE_TICKS 300 CACHE STRING "Leading ticks printed by the PIL image for the close comparison")
# -icount shift=0: 1 instruction = 1 ns of virtual time, so a 1 ms period holds 10^6
# instructions (enough for the soft-double RK4 plant on the M4F between ticks) and SysTick
# (25 MHz) counts once per 40 instructions.
set(FJ_QEMU_ICOUNT_SHIFT 0 CACHE STRING "QEMU -icount shift for target runs")
if(FJ_TARGET_CORE STREQUAL "cortex-m4f")
  set(FJ_PIL_SCALAR float)
  set(FJ_BENCH_CLOCK_HZ 168000000 CACHE STRING "Core clock for the loop-rate estimate (STM32F4-class M4F)")
else()
  set(FJ_PIL_SCALAR double)
  set(FJ_BENCH_CLOCK_HZ 400000000 CACHE STRING "Core clock for the loop-rate estimate (STM32H7-class M7)")
endif()

set(scenario_dir ${PROJECT_SOURCE_DIR}/host_sim/scenarios)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${gen_dir}/paper_scenarios.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${FJ_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gen_scenario_header.py ${gen_dir}/paper_scenarios.hpp
          kPaperCase1=${scenario_dir}/paper-case1.yaml kPaperCase2=${scenario_dir}/paper-case2.yaml
          kPaperCase1Cia402=${scenario_dir}/paper-case1-cia402.yaml
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_scenario_header.py ${scenario_dir}/paper-case1.yaml
          ${scenario_dir}/paper-case2.yaml ${scenario_dir}/paper-case1-cia402.yaml
  COMMENT "Generating the PIL scenario header from the paper YAML")
add_custom_target(fj_pil_scenarios DEPENDS ${gen_dir}/paper_scenarios.hpp)

# Per-function stack limit (-Wstack-usage, an error with -Werror): a frame above this is a
# design change to review, not a silent growth. The tick's whole call tree is bounded by the
# stack test against budgets.json.
# Reviewed at 1152: AdaptiveController::evaluate on the M7 (double) measured 1048 B once the
# regressor became a call on the model (serial chains carry kinematics); it was below 1024 before.
# Reviewed at 1280: ControllerFor<double, kAdaptive>::make (controller_setup.hpp, start-up, not
# the tick) measured 1224 B on the M7 once DesiredTrajectory carries the Fourier excitation
# reference (2 joints x 8 harmonics x 2 coefficient sets in double: 256 B, built, then copied).
set(FJ_STACK_USAGE_WARN_BYTES 1280)

function(fj_add_target_image name)
  cmake_parse_arguments(A "" "MAIN_STACK_BYTES;STACK_WARN_BYTES" "SOURCES;DEFINES" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX .elf)
  target_link_libraries(${name} PRIVATE fj_board_qemu_mps2 fj_core fj_odrive fj_cia402 fj_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${gen_dir}
                             ${PROJECT_SOURCE_DIR}/host_sim/include ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE ${A_DEFINES})
  # -fno-jump-tables: a switch becomes compare-and-branch, not `ldr pc, [table]`, so the tick's
  # call tree has no indirect branch and check_stack/check_soft_double can follow all of it.
  target_compile_options(${name} PRIVATE -fstack-usage -fcallgraph-info=su
                         -Wstack-usage=${A_STACK_WARN_BYTES} -fno-jump-tables)
  target_link_options(${name} PRIVATE -Wl,-Map=$<TARGET_FILE:${name}>.map
                      -Wl,--defsym=__main_stack_size=${A_MAIN_STACK_BYTES})
  add_dependencies(${name} fj_pil_scenarios)
endfunction()

set(core ${FJ_TARGET_CORE})
set(tools ${CMAKE_CURRENT_SOURCE_DIR})
set(board_obj_dir ${PROJECT_BINARY_DIR}/firmware/board/qemu_mps2/CMakeFiles/fj_board_qemu_mps2.dir)
set(qemu_args --qemu ${FJ_QEMU_SYSTEM_ARM} --machine ${FJ_QEMU_MACHINE} --icount-shift ${FJ_QEMU_ICOUNT_SHIFT})
set(budgets ${CMAKE_CURRENT_SOURCE_DIR}/budgets.json)

function(fj_add_image_test name label)
  add_test(NAME ${name} COMMAND ${FJ_PYTHON} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "${label}" SKIP_RETURN_CODE 77 TIMEOUT 600)
endfunction()

foreach(n 1 2)
  set(scenario paper-case${n})
  set(common_defs FJ_PIL_SCALAR=${FJ_PIL_SCALAR} FJ_PIL_SCENARIO=kPaperCase${n})
  # The simulated hardware is the host simulator's own code (heap- and exception-free).
  fj_add_target_image(fj-pil-${scenario} SOURCES src/pil_main.cpp
    ${PROJECT_SOURCE_DIR}/host_sim/src/sim_drive.cpp ${PROJECT_SOURCE_DIR}/host_sim/src/sim_cia402_drive.cpp
    ${PROJECT_SOURCE_DIR}/host_sim/src/sim_link_encoder.cpp
    MAIN_STACK_BYTES 8192
    STACK_WARN_BYTES 2048
    DEFINES ${common_defs} FJ_PIL_DURATION_S=${FJ_PIL_DURATION_S} FJ_PIL_TRACE_TICKS=${FJ_PIL_TRACE_TICKS})
  # Main stack = background worst path (the constructors) + the tick, measured by
  # check_stack.py (M4F: 952 + 1716 B, M7: 1848 + 3204 B for case 2); the test fails if the
  # reservation no longer holds both.
  if(core STREQUAL "cortex-m4f")
    set(ctrl_stack_bytes 4096)
  else()
    set(ctrl_stack_bytes 6144)
  endif()
  fj_add_target_image(fj-ctrl-${scenario} SOURCES src/controller_image_main.cpp
    MAIN_STACK_BYTES ${ctrl_stack_bytes} STACK_WARN_BYTES ${FJ_STACK_USAGE_WARN_BYTES}
    DEFINES ${common_defs} FJ_CTRL_TICKS=1000)

  set(pil_img $<TARGET_FILE:fj-pil-${scenario}>)
  set(ctrl_img $<TARGET_FILE:fj-ctrl-${scenario}>)
  fj_add_image_test(pil.${core}.${scenario}.matches_host pil ${tools}/run_pil.py ${qemu_args}
    --image ${pil_img} --fj-sim ${FJ_HOST_SIM} --scenario ${scenario} --duration ${FJ_PIL_DURATION_S}
    --tolerances ${tools}/pil_tolerances.json --core ${core}
    --out ${CMAKE_CURRENT_BINARY_DIR}/pil-out/${scenario})
  fj_add_image_test(bench.${core}.${scenario}.instructions_per_tick "pil;bench" ${tools}/run_bench.py
    ${qemu_args} --image ${pil_img} --scenario ${scenario} --core ${core}
    --clock-hz ${FJ_BENCH_CLOCK_HZ} --headroom 0.5 --budgets ${budgets} --budget-key fj-pil-${scenario}
    --out ${CMAKE_CURRENT_BINARY_DIR}/bench/target_cost_${core}_${scenario}.json)
  fj_add_image_test(pil.${core}.ctrl-${scenario}.runs pil ${tools}/run_image.py ${qemu_args}
    --image ${ctrl_img} --expect-status 0 --expect-output "CTRL_IMAGE ticks=1000 faults=0")
  foreach(img fj-pil-${scenario} fj-ctrl-${scenario})
    fj_add_image_test(budget.${core}.${img}.no_heap_exceptions_rtti "pil;budget"
      ${tools}/check_symbols.py --nm ${FJ_ARM_NM} --image $<TARGET_FILE:${img}>)
  endforeach()
  fj_add_image_test(budget.${core}.fj-ctrl-${scenario}.footprint "pil;budget" ${tools}/check_footprint.py
    --size ${FJ_ARM_SIZE} --image ${ctrl_img} --budgets ${budgets} --core ${core}
    --out ${CMAKE_CURRENT_BINARY_DIR}/bench/footprint_${core}_fj-ctrl-${scenario}.json)
  fj_add_image_test(budget.${core}.fj-ctrl-${scenario}.tick_stack "pil;budget" ${tools}/check_stack.py
    --objdump ${FJ_ARM_OBJDUMP} --image ${ctrl_img} --root SysTick_Handler
    --su-dir ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/fj-ctrl-${scenario}.dir --su-dir ${board_obj_dir}
    --budgets ${budgets} --core ${core} --budget-key fj-ctrl-${scenario}
    --out ${CMAKE_CURRENT_BINARY_DIR}/bench/stack_${core}_fj-ctrl-${scenario}.json)
  fj_add_image_test(budget.${core}.fj-pil-${scenario}.loop_tick_stack "pil;budget" ${tools}/check_stack.py
    --tick-only --objdump ${FJ_ARM_OBJDUMP} --image ${pil_img} --root SysTick_Handler
    --su-dir ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/fj-pil-${scenario}.dir --su-dir ${board_obj_dir}
    --budgets ${budgets} --core ${core} --budget-key fj-pil-${scenario}
    --out ${CMAKE_CURRENT_BINARY_DIR}/bench/stack_${core}_fj-pil-${scenario}.json)
  if(core STREQUAL "cortex-m4f")
    fj_add_image_test(budget.${core}.fj-ctrl-${scenario}.no_soft_double_in_tick "pil;budget"
      ${tools}/check_soft_double.py --objdump ${FJ_ARM_OBJDUMP} --image ${ctrl_img} --root SysTick_Handler)
    fj_add_image_test(budget.${core}.fj-pil-${scenario}.no_soft_double_in_tick "pil;budget"
      ${tools}/check_soft_double.py --objdump ${FJ_ARM_OBJDUMP} --image ${pil_img} --root SysTick_Handler)
  endif()
endforeach()

# The whole loop with CiA 402 drives (docs/drives.md): the firmware is the SYNC producer and
# speaks PDOs to simulated CiA 402 drives; the same checks as the CANSimple images' loop.
set(scenario paper-case1-cia402)
set(pil_img $<TARGET_FILE:fj-pil-${scenario}>)
fj_add_target_image(fj-pil-${scenario} SOURCES src/pil_main.cpp
  ${PROJECT_SOURCE_DIR}/host_sim/src/sim_drive.cpp ${PROJECT_SOURCE_DIR}/host_sim/src/sim_cia402_drive.cpp
  ${PROJECT_SOURCE_DIR}/host_sim/src/sim_link_encoder.cpp
  MAIN_STACK_BYTES 8192 STACK_WARN_BYTES 2048
  DEFINES FJ_PIL_SCALAR=${FJ_PIL_SCALAR} FJ_PIL_SCENARIO=kPaperCase1Cia402
          FJ_PIL_CIA402_BOOT_TABLES="paper-case1-cia402.boot_tables.hpp"
          FJ_PIL_DURATION_S=${FJ_PIL_DURATION_S} FJ_PIL_TRACE_TICKS=${FJ_PIL_TRACE_TICKS})
# hardware.cia402_boot_bus: fj-canopen-config's header of the bus file's boot tables.
target_include_directories(fj-pil-${scenario} PRIVATE ${PROJECT_SOURCE_DIR}/host_sim/drives)
fj_add_image_test(pil.${core}.${scenario}.matches_host pil ${tools}/run_pil.py ${qemu_args}
  --image ${pil_img} --fj-sim ${FJ_HOST_SIM} --scenario ${scenario} --duration ${FJ_PIL_DURATION_S}
  --tolerances ${tools}/pil_tolerances.json --core ${core}
  --out ${CMAKE_CURRENT_BINARY_DIR}/pil-out/${scenario})
fj_add_image_test(bench.${core}.${scenario}.instructions_per_tick "pil;bench" ${tools}/run_bench.py
  ${qemu_args} --image ${pil_img} --scenario ${scenario} --core ${core}
  --clock-hz ${FJ_BENCH_CLOCK_HZ} --headroom 0.5
  --out ${CMAKE_CURRENT_BINARY_DIR}/bench/target_cost_${core}_${scenario}.json)
fj_add_image_test(budget.${core}.fj-pil-${scenario}.no_heap_exceptions_rtti "pil;budget"
  ${tools}/check_symbols.py --nm ${FJ_ARM_NM} --image ${pil_img})
if(core STREQUAL "cortex-m4f")
  fj_add_image_test(budget.${core}.fj-pil-${scenario}.no_soft_double_in_tick "pil;budget"
    ${tools}/check_soft_double.py --objdump ${FJ_ARM_OBJDUMP} --image ${pil_img} --root SysTick_Handler)
endif()

# Serial arms from a URDF: one law's tick on a generated arm
# (firmware/include/fj/robots/), cost measured as in the PIL images (run_bench.py: instructions
# per tick under -icount) and asserted: the worst tick must fit the 1 kHz loop at
# FJ_BENCH_CLOCK_HZ with 50 % headroom (the worst ticks: the fj-chain-* rows of the Target cost
# table of the latest make bench run, docs/benchmarks.md). -icount counts are
# deterministic, so the verdict does not depend on the machine. robot:joints:law (law 0
# adaptive, 1 passivity_based, 2 adaptive_passivity, 3 joint_impedance with the collision
# monitor, whose own share the bench records as observer_instructions_per_tick_*). The 7-joint arm on the M7 (double), the
# 3-joint one on the M4F (float); each image is 10-30 s of compile (2026-12-24). Flash, RAM
# and tick stack are budgeted (budgets.json). The main-stack reservation holds the start-up's
# worst path (the static constructors build the adaptive law's 10 N x 10 N gain matrix by value
# and check it positive definite on a packed triangle: 6.9 KB on the M4F, 64.5 KB on the M7,
# measured by check_stack.py) plus the tick's (4.2 KB and 16 KB).
if(core STREQUAL "cortex-m4f")
  set(chain_images three_joint_arm:3:0 three_joint_arm:3:1 three_joint_arm:3:2 three_joint_arm:3:3)
  set(chain_main_stack_bytes 16384)
else()
  set(chain_images lbr_iiwa14:7:0 lbr_iiwa14:7:1 lbr_iiwa14:7:2 lbr_iiwa14:7:3)
  set(chain_main_stack_bytes 98304)
endif()
foreach(spec ${chain_images})
  string(REPLACE ":" ";" parts ${spec})
  list(GET parts 0 robot)
  list(GET parts 1 dof)
  list(GET parts 2 law)
  if(law EQUAL 0)
    set(law_name adaptive)
  elseif(law EQUAL 1)
    set(law_name passivity_based)
  elseif(law EQUAL 2)
    set(law_name adaptive_passivity)
  else()
    set(law_name joint_impedance_observer)
  endif()
  set(img fj-chain-${robot}-${law_name})
  fj_add_target_image(${img} SOURCES src/chain_tick_main.cpp MAIN_STACK_BYTES ${chain_main_stack_bytes}
    STACK_WARN_BYTES ${chain_main_stack_bytes}
    DEFINES FJ_PIL_SCALAR=${FJ_PIL_SCALAR} FJ_CHAIN_DOF=${dof} FJ_CHAIN_LAW=${law}
            FJ_CTRL_TICKS=200)
  fj_add_image_test(bench.${core}.${img}.instructions_per_tick "pil;bench" ${tools}/run_bench.py
    ${qemu_args} --image $<TARGET_FILE:${img}> --scenario ${img} --core ${core}
    --clock-hz ${FJ_BENCH_CLOCK_HZ} --headroom 0.5
    --out ${CMAKE_CURRENT_BINARY_DIR}/bench/target_cost_${core}_${img}.json)
  fj_add_image_test(budget.${core}.${img}.no_heap_exceptions_rtti "pil;budget"
    ${tools}/check_symbols.py --nm ${FJ_ARM_NM} --image $<TARGET_FILE:${img}>)
  if(core STREQUAL "cortex-m4f")
    fj_add_image_test(budget.${core}.${img}.no_soft_double_in_tick "pil;budget"
      ${tools}/check_soft_double.py --objdump ${FJ_ARM_OBJDUMP} --image $<TARGET_FILE:${img}> --root SysTick_Handler)
  endif()
  fj_add_image_test(budget.${core}.${img}.footprint "pil;budget" ${tools}/check_footprint.py
    --size ${FJ_ARM_SIZE} --image $<TARGET_FILE:${img}> --budgets ${budgets} --core ${core}
    --out ${CMAKE_CURRENT_BINARY_DIR}/bench/footprint_${core}_${img}.json)
  fj_add_image_test(budget.${core}.${img}.tick_stack "pil;budget" ${tools}/check_stack.py
    --objdump ${FJ_ARM_OBJDUMP} --image $<TARGET_FILE:${img}> --root SysTick_Handler
    --su-dir ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/${img}.dir --su-dir ${board_obj_dir}
    --budgets ${budgets} --core ${core} --budget-key ${img}
    --out ${CMAKE_CURRENT_BINARY_DIR}/bench/stack_${core}_${img}.json)
endforeach()

# The whole firmware loop on a serial arm: FirmwareLoop with the paper's
# adaptive law on the generated arm, CANSimple drives and link encoders on the in-memory bus, the
# simulated arm in the background (chain_pil_main.cpp), compared with the host scenario
# <robot>-adaptive on fj-sim's firmware path and measured as the paper-case images. The 7-joint
# arm on the M7 (double), the 3-joint one on the M4F (float). FJ_CHAIN_PIL_DURATION_S is shorter
# than the paper images' run because the background plant is the N-joint chain in double (soft
# double on the M4F): QEMU time, not target time, is what it bounds.
set(FJ_CHAIN_PIL_DURATION_S 1 CACHE STRING "Simulated seconds per serial-arm PIL run")
if(core STREQUAL "cortex-m4f")
  set(chain_pil three_joint:3)
else()
  set(chain_pil iiwa14:7)
endif()
string(REPLACE ":" ";" parts ${chain_pil})
list(GET parts 0 robot)
list(GET parts 1 dof)
set(scenario ${robot}-adaptive)
set(img fj-pil-${scenario})
set(pil_img $<TARGET_FILE:${img}>)
fj_add_target_image(${img} SOURCES src/chain_pil_main.cpp
  ${PROJECT_SOURCE_DIR}/host_sim/src/sim_drive.cpp ${PROJECT_SOURCE_DIR}/host_sim/src/sim_cia402_drive.cpp
  ${PROJECT_SOURCE_DIR}/host_sim/src/sim_link_encoder.cpp
  MAIN_STACK_BYTES ${chain_main_stack_bytes} STACK_WARN_BYTES ${chain_main_stack_bytes}
  DEFINES FJ_PIL_SCALAR=${FJ_PIL_SCALAR} FJ_CHAIN_DOF=${dof}
          FJ_CHAIN_SCENARIO="${scenario}" FJ_PIL_DURATION_S=${FJ_CHAIN_PIL_DURATION_S}
          FJ_PIL_TRACE_TICKS=${FJ_PIL_TRACE_TICKS})
fj_add_image_test(pil.${core}.${scenario}.matches_host pil ${tools}/run_pil.py ${qemu_args}
  --image ${pil_img} --fj-sim ${FJ_HOST_SIM} --scenario ${scenario} --duration ${FJ_CHAIN_PIL_DURATION_S}
  --tolerances ${tools}/pil_tolerances.json --tolerance-set chain_${FJ_PIL_SCALAR} --core ${core}
  --out ${CMAKE_CURRENT_BINARY_DIR}/pil-out/${scenario})
fj_add_image_test(bench.${core}.${scenario}.instructions_per_tick "pil;bench" ${tools}/run_bench.py
  ${qemu_args} --image ${pil_img} --scenario ${scenario} --core ${core}
  --clock-hz ${FJ_BENCH_CLOCK_HZ} --headroom 0.5
  --out ${CMAKE_CURRENT_BINARY_DIR}/bench/target_cost_${core}_${scenario}.json)
fj_add_image_test(budget.${core}.${img}.no_heap_exceptions_rtti "pil;budget"
  ${tools}/check_symbols.py --nm ${FJ_ARM_NM} --image ${pil_img})
fj_add_image_test(budget.${core}.${img}.loop_tick_stack "pil;budget" ${tools}/check_stack.py
  --tick-only --objdump ${FJ_ARM_OBJDUMP} --image ${pil_img} --root SysTick_Handler
  --su-dir ${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/${img}.dir --su-dir ${board_obj_dir}
  --budgets ${budgets} --core ${core} --budget-key ${img}
  --out ${CMAKE_CURRENT_BINARY_DIR}/bench/stack_${core}_${img}.json)
if(core STREQUAL "cortex-m4f")
  fj_add_image_test(budget.${core}.${img}.no_soft_double_in_tick "pil;budget"
    ${tools}/check_soft_double.py --objdump ${FJ_ARM_OBJDUMP} --image ${pil_img} --root SysTick_Handler)
endif()

# The 7-joint arm through CiA 402 drives booted by SDO (M7 only): the same image with
# Cia402DriveBus, whose boot tables are fj-canopen-config's header for the scenario's bus file
# and the drives' EDS (host_sim/drives/iiwa14-cia402.boot_tables.hpp, kept current by
# fj_canopen_config_cli), compared with fj-sim on iiwa14-adaptive-cia402: each drive's boot
# (ticks, SDO transfers) exactly, then the run as the CANSimple image's.
if(core STREQUAL "cortex-m7")
  set(scenario iiwa14-adaptive-cia402)
  set(img fj-pil-${scenario})
  set(cia402_img $<TARGET_FILE:${img}>)
  fj_add_target_image(${img} SOURCES src/chain_pil_main.cpp
    ${PROJECT_SOURCE_DIR}/host_sim/src/sim_drive.cpp ${PROJECT_SOURCE_DIR}/host_sim/src/sim_cia402_drive.cpp
    ${PROJECT_SOURCE_DIR}/host_sim/src/sim_link_encoder.cpp
    MAIN_STACK_BYTES ${chain_main_stack_bytes} STACK_WARN_BYTES ${chain_main_stack_bytes}
    DEFINES FJ_PIL_SCALAR=${FJ_PIL_SCALAR} FJ_CHAIN_DOF=7 FJ_CHAIN_SCENARIO="${scenario}"
            FJ_CHAIN_CIA402_BOOT_TABLES="iiwa14-cia402.boot_tables.hpp"
            FJ_PIL_DURATION_S=${FJ_CHAIN_PIL_DURATION_S} FJ_PIL_TRACE_TICKS=${FJ_PIL_TRACE_TICKS})
  target_include_directories(${img} PRIVATE ${PROJECT_SOURCE_DIR}/host_sim/drives)
  fj_add_image_test(pil.${core}.${scenario}.matches_host pil ${tools}/run_pil.py ${qemu_args}
    --image ${cia402_img} --fj-sim ${FJ_HOST_SIM} --scenario ${scenario} --duration ${FJ_CHAIN_PIL_DURATION_S}
    --tolerances ${tools}/pil_tolerances.json --tolerance-set chain_${FJ_PIL_SCALAR} --core ${core}
    --out ${CMAKE_CURRENT_BINARY_DIR}/pil-out/${scenario})
  fj_add_image_test(bench.${core}.${scenario}.instructions_per_tick "pil;bench" ${tools}/run_bench.py
    ${qemu_args} --image ${cia402_img} --scenario ${scenario} --core ${core}
    --clock-hz ${FJ_BENCH_CLOCK_HZ} --headroom 0.5
    --out ${CMAKE_CURRENT_BINARY_DIR}/bench/target_cost_${core}_${scenario}.json)
  fj_add_image_test(budget.${core}.${img}.no_heap_exceptions_rtti "pil;budget"
    ${tools}/check_symbols.py --nm ${FJ_ARM_NM} --image ${cia402_img})
  set(scenario ${robot}-adaptive)
endif()

# The collision monitor in the whole loop on the M4F (float): three_joint-adaptive with the
# momentum observer in FirmwareLoop and a 10 N m push on joint 2 mid-move (three_joint-impact),
# compared with fj-sim: the same contact and collision events at the same ticks, the run as the
# image without the monitor is (chain_pil_main.cpp, FJ_CHAIN_IMPACT).
if(core STREQUAL "cortex-m4f")
  set(scenario three_joint-impact)
  set(img fj-pil-${scenario})
  set(impact_img $<TARGET_FILE:${img}>)
  fj_add_target_image(${img} SOURCES src/chain_pil_main.cpp
    ${PROJECT_SOURCE_DIR}/host_sim/src/sim_drive.cpp ${PROJECT_SOURCE_DIR}/host_sim/src/sim_cia402_drive.cpp
    ${PROJECT_SOURCE_DIR}/host_sim/src/sim_link_encoder.cpp
    MAIN_STACK_BYTES ${chain_main_stack_bytes} STACK_WARN_BYTES ${chain_main_stack_bytes}
    DEFINES FJ_PIL_SCALAR=${FJ_PIL_SCALAR} FJ_CHAIN_DOF=3 FJ_CHAIN_SCENARIO="${scenario}" FJ_CHAIN_IMPACT=1
            FJ_PIL_DURATION_S=${FJ_CHAIN_PIL_DURATION_S} FJ_PIL_TRACE_TICKS=${FJ_PIL_TRACE_TICKS})
  fj_add_image_test(pil.${core}.${scenario}.matches_host pil ${tools}/run_pil.py ${qemu_args}
    --image ${impact_img} --fj-sim ${FJ_HOST_SIM} --scenario ${scenario} --duration ${FJ_CHAIN_PIL_DURATION_S}
    --tolerances ${tools}/pil_tolerances.json --tolerance-set chain_${FJ_PIL_SCALAR} --core ${core}
    --out ${CMAKE_CURRENT_BINARY_DIR}/pil-out/${scenario})
  fj_add_image_test(bench.${core}.${scenario}.instructions_per_tick "pil;bench" ${tools}/run_bench.py
    ${qemu_args} --image ${impact_img} --scenario ${scenario} --core ${core}
    --clock-hz ${FJ_BENCH_CLOCK_HZ} --headroom 0.5
    --out ${CMAKE_CURRENT_BINARY_DIR}/bench/target_cost_${core}_${scenario}.json)
  fj_add_image_test(budget.${core}.${img}.no_heap_exceptions_rtti "pil;budget"
    ${tools}/check_symbols.py --nm ${FJ_ARM_NM} --image ${impact_img})
  fj_add_image_test(budget.${core}.${img}.no_soft_double_in_tick "pil;budget"
    ${tools}/check_soft_double.py --objdump ${FJ_ARM_OBJDUMP} --image ${impact_img} --root SysTick_Handler)
  set(scenario ${robot}-adaptive)
endif()

# The same loop's firmware alone (chain_firmware_main.cpp: no simulated hardware), for what a
# board's flash and RAM hold: budgeted as the fj-chain images are (budgets.json).
set(img fj-fw-${robot}-adaptive)
fj_add_target_image(${img} SOURCES src/chain_firmware_main.cpp
  MAIN_STACK_BYTES ${chain_main_stack_bytes} STACK_WARN_BYTES ${chain_main_stack_bytes}
  DEFINES FJ_PIL_SCALAR=${FJ_PIL_SCALAR} FJ_CHAIN_DOF=${dof} FJ_CTRL_TICKS=1000)
fj_add_image_test(pil.${core}.${img}.runs pil ${tools}/run_image.py ${qemu_args}
  --image $<TARGET_FILE:${img}> --expect-status 0 --expect-output "CTRL_IMAGE ticks=1000")
fj_add_image_test(budget.${core}.${img}.no_heap_exceptions_rtti "pil;budget"
  ${tools}/check_symbols.py --nm ${FJ_ARM_NM} --image $<TARGET_FILE:${img}>)
fj_add_image_test(budget.${core}.${img}.footprint "pil;budget" ${tools}/check_footprint.py
  --size ${FJ_ARM_SIZE} --image $<TARGET_FILE:${img}> --budgets ${budgets} --core ${core}
  --out ${CMAKE_CURRENT_BINARY_DIR}/bench/footprint_${core}_${img}.json)

# What sampling the references costs at late run times (exact RunTime against float seconds):
# docs/benchmarks.md, "References at late run times".
fj_add_target_image(fj-reference-cost SOURCES src/reference_cost_main.cpp MAIN_STACK_BYTES 4096
  STACK_WARN_BYTES ${FJ_STACK_USAGE_WARN_BYTES} DEFINES FJ_PIL_SCALAR=${FJ_PIL_SCALAR})
fj_add_image_test(bench.${core}.reference_cost_at_late_times "pil;bench" ${tools}/run_image.py ${qemu_args}
  --image $<TARGET_FILE:fj-reference-cost> --expect-status 0 --expect-output "REFCOST ticks=10000000000 ")

fj_add_target_image(fj-board-selftest SOURCES src/board_selftest_main.cpp MAIN_STACK_BYTES 2048
  STACK_WARN_BYTES ${FJ_STACK_USAGE_WARN_BYTES})
fj_add_target_image(fj-board-fault SOURCES src/board_selftest_main.cpp MAIN_STACK_BYTES 2048
  STACK_WARN_BYTES ${FJ_STACK_USAGE_WARN_BYTES} DEFINES FJ_SELFTEST_FAULT)
fj_add_image_test(board.${core}.selftest pil ${tools}/run_image.py ${qemu_args}
  --image $<TARGET_FILE:fj-board-selftest> --expect-status 0 --expect-output "SELFTEST systick_counts=")
fj_add_image_test(board.${core}.hard_fault_exits_nonzero pil ${tools}/run_image.py ${qemu_args}
  --image $<TARGET_FILE:fj-board-fault> --expect-status 3 --expect-output "fatal: hard fault pc=")

# The checkers must fail on an image that breaks the rules (WILL_FAIL: these pass only when the
# checker reports the violation).
fj_add_target_image(fj-budget-canary SOURCES src/budget_canary_main.cpp MAIN_STACK_BYTES 2048
  STACK_WARN_BYTES ${FJ_STACK_USAGE_WARN_BYTES})
fj_add_image_test(budget.${core}.symbol_check_catches_heap "pil;budget" ${tools}/check_symbols.py
  --nm ${FJ_ARM_NM} --image $<TARGET_FILE:fj-budget-canary>)
set_tests_properties(budget.${core}.symbol_check_catches_heap PROPERTIES WILL_FAIL TRUE)
if(core STREQUAL "cortex-m4f")
  fj_add_image_test(budget.${core}.soft_double_check_catches_double "pil;budget"
    ${tools}/check_soft_double.py --objdump ${FJ_ARM_OBJDUMP} --image $<TARGET_FILE:fj-budget-canary>
    --root SysTick_Handler)
  set_tests_properties(budget.${core}.soft_double_check_catches_double PROPERTIES WILL_FAIL TRUE)
endif()
