find_package(GTest QUIET)
if(NOT GTest_FOUND)
  fj_missing_package(GTest "libgtest-dev libgmock-dev" "unit;closed_loop;hil;cluster;python;socketcan"
                     "the test tiers")
  add_custom_target(fj_preset_host_release)
  add_custom_target(fj_preset_host_asan)
  return()
endif()
include(GoogleTest)

# Shared test support: the operator-new trap and helpers. Linked into every test binary.
add_library(fj_test_support STATIC support/alloc_trap.cpp)
target_include_directories(fj_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(fj_test_support PUBLIC GTest::gtest Eigen3::Eigen PRIVATE fj_warnings)
target_compile_definitions(fj_test_support PUBLIC EIGEN_RUNTIME_NO_MALLOC)

# Per tier, the targets its tests run: target fj_tier_<label> builds exactly those, so a preset
# that runs some tiers builds only what they need (host-asan: fj_tier_unit, fj_tier_socketcan).
# fj_tier_needs(LABEL TARGET...): a test of LABEL runs TARGET (a tool, a helper binary).
function(fj_tier_needs label)
  set_property(GLOBAL APPEND PROPERTY FJ_TIER_TARGETS_${label} ${ARGN})
  set_property(GLOBAL APPEND PROPERTY FJ_TIER_LABELS ${label})
endfunction()

# fj_add_test(NAME LABEL SOURCES... [LIBS ...])
function(fj_add_test name label)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  # One translation unit per test binary: its sources share GoogleTest's, Eigen's and the laws'
  # instantiations, which then compile once (tests/baselines: 137 s of compile as eight units,
  # 73 s as one, measured 2026-12-15). Helpers in the sources' anonymous namespaces must
  # therefore have distinct names within a binary.
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  target_link_libraries(${name} PRIVATE fj_core fj_odrive fj_test_support GTest::gtest_main fj_warnings ${ARG_LIBS})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  fj_tier_needs(${label} ${name})
endfunction()

add_subdirectory(unit)
add_subdirectory(closed_loop)
foreach(dir protocol sim_hw loop baselines socketcan bench hil comparison robots identify python docs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

get_property(fj_tier_labels GLOBAL PROPERTY FJ_TIER_LABELS)
list(REMOVE_DUPLICATES fj_tier_labels)
foreach(label ${fj_tier_labels})
  get_property(targets GLOBAL PROPERTY FJ_TIER_TARGETS_${label})
  list(REMOVE_DUPLICATES targets)
  add_custom_target(fj_tier_${label} DEPENDS ${targets})
endforeach()

# One target per host preset that make test builds (CMakePresets.json): `cmake --build` given
# several targets builds them one after another with the Makefile generator, each down to its
# last single-threaded compile and link. host-release's four left one core idle for about
# 100 s of a 270 s build (vmstat during make test, 2026-12-21).
# fj_preset_targets(NAME TARGET...): NAME builds those of TARGET... that exist.
function(fj_preset_targets name)
  set(deps "")
  foreach(t ${ARGN})
    if(TARGET ${t})
      list(APPEND deps ${t})
    endif()
  endforeach()
  add_custom_target(${name} DEPENDS ${deps})
endfunction()
fj_preset_targets(fj_preset_host_release fj-jitter fj_tier_closed_loop fj_tier_hil fj_tier_cluster fj_tier_python)
fj_preset_targets(fj_preset_host_asan fj_tier_unit fj_tier_socketcan)
