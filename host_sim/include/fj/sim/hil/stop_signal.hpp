#pragma once
// SIGINT / SIGTERM for the HIL tools: the handler only sets a flag; the loop polls it each
// period (its clock_nanosleep returns early with EINTR, SA_RESTART is off on purpose).
#include <csignal>

namespace fj::sim::hil {

/// Installs the handlers, then unblocks SIGINT and SIGTERM (a signal pending since start-up is
/// delivered then). Call once before the loop.
void install_stop_handlers();
/// True once SIGINT or SIGTERM arrived.
bool stop_requested();

}  // namespace fj::sim::hil
