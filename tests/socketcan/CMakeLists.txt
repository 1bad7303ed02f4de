# SocketCAN backend tests (label `socketcan`).
#  - fj_socketcan_unit: what needs no CAN bus (error-frame mapping, frame and time conversion,
#    option checks, the no-CAN-kernel message); runs directly on any host.
#  - fj_socketcan_test: the backend on a live vcan0, plus cansend -> FrameDecoder interop.
#    Registered as one ctest test run through toolchain/with-vcan: directly where the host has
#    vcan0, else inside a QEMU guest with Debian's kernel (toolchain/vm-run; one boot, ~10 s,
#    for the whole binary).
#  - socketcan_vcan_host_branch: boots a guest (a machine with vcan0 up) and runs the same
#    with-vcan command there (one test case of the binary), asserting the direct branch was
#    taken and the binary passed: the path a host with vcan0 takes, which these machines'
#    kernels cannot offer.
#  - socketcan_candump_decode: candump -L a few cansend frames (with-vcan), decode the log with
#    the DBC on the host (tools/decode_candump.py, python3-can + python3-canmatrix), check values.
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

# The QEMU guest runs a real x86-64 kernel, so sanitizer builds run there too (User-Mode Linux,
# toolchain/uml-run, cannot map ASan's shadow memory).
add_test(NAME socketcan_vcan
  COMMAND ${FJ_WITH_VCAN} $<TARGET_FILE:fj_socketcan_test> --gtest_filter=-SocketCanMultiBus.*)
fj_tier_needs(socketcan fj_socketcan_test)
# hal::MultiCanBus on two interfaces (several buses, one per joint group).
add_test(NAME socketcan_multi_bus
  COMMAND ${FJ_WITH_VCAN} --iface vcan0 --iface vcan1 $<TARGET_FILE:fj_socketcan_test>
          --gtest_filter=SocketCanMultiBus.*)
set_tests_properties(socketcan_vcan socketcan_multi_bus PROPERTIES LABELS socketcan TIMEOUT 120 SKIP_RETURN_CODE 77)

# with-vcan's direct branch (shown with one test case), candump decoded with the DBC, and
# fj-stream on the bus. They run in every build, host-asan included: make test runs this tier
# there only.
add_test(NAME socketcan_vcan_host_branch
  COMMAND ${PROJECT_SOURCE_DIR}/toolchain/vm-run --vcan vcan0 --
          ${CMAKE_CURRENT_SOURCE_DIR}/host_branch_test.sh ${FJ_WITH_VCAN}
          $<TARGET_FILE:fj_socketcan_test> --gtest_brief=1
          --gtest_filter=SocketCanVcan.FrameSentOnOneSocketArrivesOnTheOtherWithAKernelTimestamp)
set_tests_properties(socketcan_vcan_host_branch PROPERTIES LABELS socketcan TIMEOUT 180)

add_test(NAME socketcan_candump_decode
  COMMAND ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/candump_decode_test.py
          --with-vcan ${FJ_WITH_VCAN}
          --capture ${CMAKE_CURRENT_SOURCE_DIR}/candump_capture.sh
          --decoder ${PROJECT_SOURCE_DIR}/tools/decode_candump.py
          --dbc ${PROJECT_SOURCE_DIR}/docs/can/flexjoint.dbc
          --workdir ${CMAKE_CURRENT_BINARY_DIR}/candump_decode)
set_tests_properties(socketcan_candump_decode PROPERTIES
  LABELS socketcan TIMEOUT 120 SKIP_RETURN_CODE 77)

# fj-stream over vcan0, logged by candump and decoded with the DBC (tests/socketcan/stream_test.py).
if(TARGET fj-stream)
  add_test(NAME socketcan_fj_stream
    COMMAND ${FJ_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/stream_test.py
            --fj-stream $<TARGET_FILE:fj-stream> --with-vcan ${FJ_WITH_VCAN}
            --capture ${CMAKE_CURRENT_SOURCE_DIR}/candump_capture.sh
            --decoder ${PROJECT_SOURCE_DIR}/tools/decode_candump.py
            --dbc ${PROJECT_SOURCE_DIR}/docs/can/flexjoint.dbc
            --workdir ${CMAKE_CURRENT_BINARY_DIR}/fj_stream)
  set_tests_properties(socketcan_fj_stream PROPERTIES LABELS socketcan TIMEOUT 180 SKIP_RETURN_CODE 77)
  fj_tier_needs(socketcan fj-stream)
endif()
