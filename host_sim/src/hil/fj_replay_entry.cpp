// fj-replay (fj_replay_main.cpp, compiled in loop_tools.cpp).
#include "hil/loop_tools.hpp"

int main(int argc, char** argv) { return fj_replay_tool(argc, argv); }
