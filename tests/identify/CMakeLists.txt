# fj-identify (host_sim/include/fj/sim/identify/): a quantised log of the 3-joint arm from the
# simulator, identified and checked against the truth, on a trajectory it never saw too; the
# tool's refusals of bad logs. Label closed_loop: the tests run the closed loop to make their logs
# (host-release, about 1 s of CPU).
if(NOT TARGET fj_identify)
  return()  # Ceres missing: named at configure, and by the failing test setup.missing.Ceres
endif()
set(fj_identify_test_sources identify_test.cpp filter_test.cpp closed_loop_proof_test.cpp)
if(TARGET fj_hil)
  list(APPEND fj_identify_test_sources candump_test.cpp cansimple_candump_test.cpp)  # fj-identify --candump (fj_hil's reader)
endif()
fj_add_test(fj_identify_test closed_loop SOURCES ${fj_identify_test_sources}
            LIBS fj_identify fj_sim fj_sim_chains)
target_compile_definitions(fj_identify_test PRIVATE FJ_ROBOT_DIR="${PROJECT_SOURCE_DIR}/host_sim/robots"
                                                    FJ_IDENTIFY_BIN="$<TARGET_FILE:fj-identify>")
target_compile_options(fj_identify_test PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
fj_tier_needs(closed_loop fj-identify)

# The proof at full size, not a test: built by `make bench` only (tools/bench/identify_proof.sh).
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
add_executable(fj-identify-proof EXCLUDE_FROM_ALL identify_proof_main.cpp)
target_link_libraries(fj-identify-proof PRIVATE fj_identify fj_sim fj_sim_chains CLI11::CLI11 yaml-cpp fj_warnings)
