// fj-controller (fj_controller_main.cpp, compiled in loop_tools.cpp).
#include "hil/loop_tools.hpp"

int main(int argc, char** argv) { return fj_controller_tool(argc, argv); }
