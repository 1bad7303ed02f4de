# The portable core: header-only, no heap, no exceptions, no RTTI, no board headers.
# It depends on Eigen (fixed-size only) and on the HAL's value types, nothing else.
add_library(fj_core INTERFACE)
target_include_directories(fj_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fj_core INTERFACE Eigen3::Eigen fj_hal)
# Eigen must never fall back to the heap or to its own assertion-based malloc checks silently:
# fixed-size objects only, and no alignment-driven allocation surprises.
target_compile_definitions(fj_core INTERFACE EIGEN_MPL2_ONLY)
