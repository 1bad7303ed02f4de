cmake_minimum_required(VERSION 3.25)
project(flexjoint VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FJ_BUILD_HOST "Build the host simulator, tools and tests" ON)
option(FJ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# Strict warnings for every target the project writes (third-party headers come in as SYSTEM).
add_library(fj_warnings INTERFACE)
target_compile_options(fj_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion -Werror)

# Sanitizers: ASan and UBSan, minus UBSan's null, alignment and pointer-overflow checks. Null
# and alignment guard every Eigen element access and nearly double the compile time of the
# Eigen-heavy translation units (model_properties_test.cpp at -O1: 28.4 s with them, 18.5 s
# without, measured 2026-12-15); a null dereference still stops the test as ASan's SEGV report,
# and fixed-size Eigen objects' alignment is Eigen's own assertion, on in this build (no NDEBUG).
# Uninitialised locals are
# filled with 0xFE bytes (a float of -1.7e38, a double of -5.5e303), so a read before the first
# write (an Eigen matrix of jets is uninitialised, fj/math/jet.hpp) shows as a wrong result.
# pointer-overflow (wrap-around of pointer arithmetic, every Eigen index expression) cost 18 % of
# the compile of the unit tier's largest unit (tests/unit's fj_unit_model, g++ 12 -Og -g1:
# 87 CPU-s with it, 72 s without); an access out of bounds is still ASan's report, and the
# clang fuzz builds (tests/protocol/run_fuzz*.sh) keep the whole of UBSan.
if(FJ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=null,alignment,pointer-overflow
                      -fno-sanitize-recover=all -fno-omit-frame-pointer -ftrivial-auto-var-init=pattern)
  add_link_options(-fsanitize=address,undefined)
endif()

# ccache when present: repeated builds of the same preset on one machine (a fresh clone on a
# new machine gains nothing).
find_program(FJ_CCACHE ccache)
if(FJ_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${FJ_CCACHE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# The demo's packages (toolchain/setup.sh demo) are REQUIRED; a package only a test tier or a
# tool beyond fj-sim needs is optional, so host-release configures for `make demo` without it.
# fj_missing_package(PKG DEBIAN LABELS WHAT): PKG is absent, so WHAT is not built. A warning
# at configure, and a failing test named setup.missing.PKG in the tiers LABELS, so make test
# (toolchain/setup.sh test installs every package) cannot pass with a tier left out.
function(fj_missing_package pkg debian labels what)
  message(WARNING "${pkg} not found (Debian ${debian}): ${what} not built. "
                  "`toolchain/setup.sh test` installs it (make test does).")
  set_property(GLOBAL APPEND PROPERTY FJ_MISSING_PACKAGES ${pkg})
  set_property(GLOBAL PROPERTY FJ_MISSING_${pkg}_LABELS "${labels}")
  set_property(GLOBAL PROPERTY FJ_MISSING_${pkg}_TEXT "${pkg} not found (Debian ${debian}): ${what} not built; run toolchain/setup.sh test")
endfunction()

add_subdirectory(hal)
add_subdirectory(firmware)

if(FJ_BUILD_HOST)
  add_subdirectory(host_sim)
  # `import flexjoint` (pybind11): the tools' library from Python (docs/python.md).
  add_subdirectory(host_sim/python)
  enable_testing()
  add_subdirectory(tests)
  get_property(fj_missing GLOBAL PROPERTY FJ_MISSING_PACKAGES)
  foreach(pkg ${fj_missing})
    get_property(labels GLOBAL PROPERTY FJ_MISSING_${pkg}_LABELS)
    get_property(text GLOBAL PROPERTY FJ_MISSING_${pkg}_TEXT)
    add_test(NAME setup.missing.${pkg} COMMAND sh -c "echo \"$1\" >&2; exit 1" sh "${text}")
    set_tests_properties(setup.missing.${pkg} PROPERTIES LABELS "${labels}")
  endforeach()
endif()

# Bare-metal builds (presets cortex-m4f, cortex-m7; FJ_BUILD_HOST=OFF): the QEMU MPS2 board
# port and the processor-in-the-loop images with their budget tests.
if(CMAKE_CROSSCOMPILING AND FJ_TARGET_CORE)
  add_subdirectory(firmware/board/qemu_mps2)
  enable_testing()
  add_subdirectory(tests/pil)
endif()
