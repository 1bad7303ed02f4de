#include "fj/sim/hil/stop_signal.hpp"

#include <signal.h>

namespace fj::sim::hil {
namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_stop(int) { g_stop = 1; }
}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: the sleep returns with EINTR
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // fj-hil starts the tools with both signals blocked, so one sent early stays pending until
  // here instead of killing a process that has no handler yet; delivered now, it sets the flag.
  sigset_t both;
  sigemptyset(&both);
  sigaddset(&both, SIGINT);
  sigaddset(&both, SIGTERM);
  sigprocmask(SIG_UNBLOCK, &both, nullptr);
}

bool stop_requested() { return g_stop != 0; }

}  // namespace fj::sim::hil
