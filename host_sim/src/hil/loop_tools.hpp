#pragma once
// The mains of fj-controller and fj-replay (fj_controller_main.cpp, fj_replay_main.cpp), both
// compiled in one translation unit, loop_tools.cpp: each runs
// FirmwareLoop<DelayCompensatedController<Law, DelayPredictor<Model>>, AnyDriveBus<N>> over a
// hal::CanBus for every law on every arm (hil/compensated_law.hpp), and in one unit each of
// those instantiations is compiled once for both tools instead of once per tool.
int fj_controller_tool(int argc, char** argv);
int fj_replay_tool(int argc, char** argv);
