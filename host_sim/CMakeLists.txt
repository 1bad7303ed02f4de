# Host simulator: plant, scenarios, runner and the command-line tools. May use the heap.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

add_library(fj_sim STATIC src/scenario.cpp src/runner.cpp)
target_include_directories(fj_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fj_sim PUBLIC fj_core yaml-cpp nlohmann_json::nlohmann_json PRIVATE fj_warnings)
target_compile_definitions(fj_sim PRIVATE FJ_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios")

add_executable(fj-sim src/fj_sim_main.cpp)
target_link_libraries(fj-sim PRIVATE fj_sim CLI11::CLI11 fj_warnings)
# Simulated hardware (issue 3, item 4): CAN bus, drives, link encoders, the lockstep rig.
target_sources(fj_sim PRIVATE src/sim_can_bus.cpp src/sim_drive.cpp src/sim_link_encoder.cpp
                              src/hardware_rig.cpp)
