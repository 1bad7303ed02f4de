# SocketCAN backend tests (label `socketcan`).
#  - fj_socketcan_unit: what needs no CAN bus (error-frame mapping, frame and time conversion,
#    option checks, the no-CAN-kernel message); runs directly on any host.
#  - socketcan_vcan, socketcan_multi_bus: fj_socketcan_test, the backend on a live vcan0 (and
#    vcan1), plus cansend -> FrameDecoder interop.
#  - socketcan_vcan_host_branch: with-vcan run inside a machine that has vcan0 up (the guest),
#    asserting the direct branch was taken and the binary passed: the path a host with vcan0
#    takes, which these machines' kernels cannot offer.
#  - socketcan_candump_decode: candump -L a few cansend frames, decode the log with the DBC on
#    the host (tools/decode_candump.py, python3-can + python3-canmatrix), check values.
#  - socketcan_fj_stream: fj-stream's waypoints over vcan0, logged and decoded the same way.
# Their bus work runs in the socketcan_guest fixture, below: one boot of a QEMU guest with
# Debian's kernel (toolchain/with-vcan, toolchain/vm-run), or directly on a host with vcan0.
set(FJ_WITH_VCAN ${PROJECT_SOURCE_DIR}/toolchain/with-vcan)
set(FJ_SYSTEM_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with python3-can and python3-canmatrix")

fj_add_test(fj_socketcan_unit socketcan SOURCES
  error_frame_state_test.cpp frame_conversion_test.cpp open_errors_test.cpp
  LIBS fj_socketcan)

add_executable(fj_socketcan_test
  vcan_main.cpp vcan_io_test.cpp vcan_bus_state_test.cpp cansend_decode_test.cpp vcan_multi_bus_test.cpp
  vcan_fd_test.cpp)
target_link_libraries(fj_socketcan_test PRIVATE
  fj_socketcan fj_core fj_odrive fj_test_support GTest::gtest fj_warnings)

# Every test below that needs a bus runs in one guest boot (or directly on a host with vcan0 and
# vcan1): the fixture socketcan_guest runs guest_batch.sh through toolchain/with-vcan, which
# runs each test's command in turn and keeps its output and exit status; each test then reports
# its own (guest_result.sh), and the python tests check their captures on the host. One boot
# instead of five: a boot is 20-30 s of emulated CPU under load (make test, 2026-12-21). The QEMU
# guest runs a real x86-64 kernel, so sanitizer builds run there too (User-Mode Linux,
# toolchain/uml-run, cannot map ASan's shadow memory).
set(fj_guest_out ${CMAKE_CURRENT_BINARY_DIR}/guest)
set(fj_batch "")
# fj_guest_step(NAME WORDS...): one line of the batch (words joined by tabs).
macro(fj_guest_step name)
  string(REPLACE ";" "\t" fj_words "${ARGN}")
  string(APPEND fj_batch "${name}\t${fj_words}\n")
endmacro()
fj_guest_step(vcan $<TARGET_FILE:fj_socketcan_test> --gtest_filter=-SocketCanMultiBus.*)
# hal::MultiCanBus on two interfaces (several buses, one per joint group).
fj_guest_step(multi_bus $<TARGET_FILE:fj_socketcan_test> --gtest_filter=SocketCanMultiBus.*)
# with-vcan's direct branch (shown with one test case): the guest is a machine with vcan0 up.
fj_guest_step(host_branch ${CMAKE_CURRENT_SOURCE_DIR}/host_branch_test.sh ${FJ_WITH_VCAN}
              $<TARGET_FILE:fj_socketcan_test> --gtest_brief=1
              --gtest_filter=SocketCanVcan.FrameSentOnOneSocketArrivesOnTheOtherWithAKernelTimestamp)
set(fj_candump_args --with-vcan ${FJ_WITH_VCAN} --capture ${CMAKE_CURRENT_SOURCE_DIR}/candump_capture.sh
    --decoder ${PROJECT_SOURCE_DIR}/tools/decode_candump.py --dbc ${PROJECT_SOURCE_DIR}/docs/can/flexjoint.dbc
    --workdir ${CMAKE_CURRENT_BINARY_DIR}/candump_decode)
fj_guest_step(candump_capture ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/candump_decode_test.py
              ${fj_candump_args} --phase capture)
if(TARGET fj-stream)
  set(fj_stream_args --fj-stream $<TARGET_FILE:fj-stream> --with-vcan ${FJ_WITH_VCAN}
      --capture ${CMAKE_CURRENT_SOURCE_DIR}/candump_capture.sh --decoder ${PROJECT_SOURCE_DIR}/tools/decode_candump.py
      --dbc ${PROJECT_SOURCE_DIR}/docs/can/flexjoint.dbc --workdir ${CMAKE_CURRENT_BINARY_DIR}/fj_stream)
  fj_guest_step(stream_capture ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/stream_test.py
                ${fj_stream_args} --phase capture)
  fj_tier_needs(socketcan fj-stream)
endif()
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/guest_batch.txt CONTENT "${fj_batch}")
add_test(NAME socketcan_guest
  COMMAND ${FJ_WITH_VCAN} --iface vcan0 --iface vcan1 ${CMAKE_CURRENT_SOURCE_DIR}/guest_batch.sh
          ${fj_guest_out} ${CMAKE_CURRENT_BINARY_DIR}/guest_batch.txt)
set(fj_guest_stage $<TARGET_FILE:fj_socketcan_test>)
if(TARGET fj-stream)
  string(APPEND fj_guest_stage ":$<TARGET_FILE:fj-stream>")
endif()
# FJ_GUEST_STAGE (toolchain/guest-init): the binaries the batch executes, paged from the guest's
# RAM rather than over 9p.
set_tests_properties(socketcan_guest PROPERTIES LABELS socketcan TIMEOUT 900 FIXTURES_SETUP fj_socketcan_guest
                     ENVIRONMENT "FJ_GUEST_STAGE=${fj_guest_stage}")
fj_tier_needs(socketcan fj_socketcan_test)

# fj_guest_test(TEST STEP): the ctest test reporting STEP's verdict.
function(fj_guest_test test step)
  add_test(NAME ${test} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/guest_result.sh ${fj_guest_out} ${step})
  set_tests_properties(${test} PROPERTIES LABELS socketcan TIMEOUT 60 SKIP_RETURN_CODE 77
                       FIXTURES_REQUIRED fj_socketcan_guest)
endfunction()
fj_guest_test(socketcan_vcan vcan)
fj_guest_test(socketcan_multi_bus multi_bus)
fj_guest_test(socketcan_vcan_host_branch host_branch)
# candump -L of a few cansend frames (captured in the batch), decoded with the DBC on the host
# (tools/decode_candump.py, python3-can + python3-canmatrix), values checked.
add_test(NAME socketcan_candump_decode
  COMMAND ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/candump_decode_test.py ${fj_candump_args} --phase check)
set_tests_properties(socketcan_candump_decode PROPERTIES LABELS socketcan TIMEOUT 120 SKIP_RETURN_CODE 77
                     FIXTURES_REQUIRED fj_socketcan_guest)
# fj-stream over vcan0, logged by candump and decoded with the DBC (tests/socketcan/stream_test.py).
if(TARGET fj-stream)
  add_test(NAME socketcan_fj_stream
    COMMAND ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/stream_test.py ${fj_stream_args} --phase check)
  set_tests_properties(socketcan_fj_stream PROPERTIES LABELS socketcan TIMEOUT 180 SKIP_RETURN_CODE 77
                       FIXTURES_REQUIRED fj_socketcan_guest)
endif()
