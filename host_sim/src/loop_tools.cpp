// fj-controller's and fj-replay's code in one translation unit (hil/loop_tools.hpp says why);
// their executables are hil/fj_controller_entry.cpp and hil/fj_replay_entry.cpp around it.
#include "fj_controller_main.cpp"
#include "fj_replay_main.cpp"
