fj_add_test(fj_loop unit SOURCES supervisor_test.cpp firmware_loop_test.cpp loop_clock_test.cpp
  velocity_estimator_test.cpp own_drive_example_test.cpp
  LIBS fj_cia402)
# The firmware core must build without exceptions and RTTI.
target_compile_options(fj_loop PRIVATE -fno-exceptions -fno-rtti)
