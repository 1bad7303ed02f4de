#pragma once
// The three call contexts named in the `///` comment of every HAL method.
//
//   interrupt  - an interrupt service routine (or, on the host, a signal handler or another
//                thread that preempts the loop). Must not block, allocate, lock or log.
//   loop       - the fixed-rate control tick. Bounded time, no heap, no blocking; exactly one
//                loop context runs at a time.
//   background - start-up, shutdown, diagnostics, the idle task. May take time; never runs
//                concurrently with the loop on the same object unless a method says so.
//
// A method marked "any context" is safe from all three concurrently (it reads a register or
// an atomic snapshot). Backends document anything stricter in their own headers.
#include <cstdint>

namespace fj::hal {

// For backends that want to check the contract at run time (e.g. an ISR-active register test
// in a debug build). Numbers are stable.
enum class CallContext : std::uint8_t {
  kInterrupt = 0,
  kLoop = 1,
  kBackground = 2,
};

}  // namespace fj::hal
