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

# Sanitizers: ASan and UBSan, minus UBSan's null and alignment checks. Those two guard every
# Eigen element access and nearly double the compile time of the Eigen-heavy translation units
# (model_properties_test.cpp at -O1: 28.4 s with them, 18.5 s without, measured 2026-12-15);
# a null dereference still stops the test as ASan's SEGV report, and fixed-size Eigen objects'
# alignment is Eigen's own assertion, on in this build (no NDEBUG). Uninitialised locals are
# filled with 0xFE bytes (a float of -1.7e38, a double of -5.5e303), so a read before the first
# write (an Eigen matrix of jets is uninitialised, fj/math/jet.hpp) shows as a wrong result.
if(FJ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=null,alignment -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -ftrivial-auto-var-init=pattern)
  add_link_options(-fsanitize=address,undefined)
endif()

# ccache when present: repeated builds of the same preset on one machine (a fresh clone on a
# new machine gains nothing).
find_program(FJ_CCACHE ccache)
if(FJ_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${FJ_CCACHE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(hal)
add_subdirectory(firmware)

if(FJ_BUILD_HOST)
  add_subdirectory(host_sim)
  # `import flexjoint` (pybind11): the tools' library from Python (docs/python.md).
  add_subdirectory(host_sim/python)
  enable_testing()
  add_subdirectory(tests)
endif()

# Bare-metal builds (presets cortex-m4f, cortex-m7; FJ_BUILD_HOST=OFF): the QEMU MPS2 board
# port and the processor-in-the-loop images with their budget tests.
if(CMAKE_CROSSCOMPILING AND FJ_TARGET_CORE)
  add_subdirectory(firmware/board/qemu_mps2)
  enable_testing()
  add_subdirectory(tests/pil)
endif()
