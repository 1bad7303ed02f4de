// What newlib and libstdc++ expect from a bare-metal program that has no crt0 and no OS.
// Everything that would report an error ends the run through semihosting with a nonzero status;
// nothing here allocates.
#include "fj/board/console.hpp"
#include "fj/board/semihosting.hpp"

extern "C" {

// -nostartfiles: constructors run from the reset handler (init_array); nothing uses these.
void _init() {}
void _fini() {}

// assert() in a build without NDEBUG (newlib's version would pull in fprintf and malloc).
[[noreturn]] void __assert_func(const char* file, int line, const char* /*func*/,
                                const char* expression) {
  fj::board::console()
      .text("fatal: assertion failed: ")
      .text(expression)
      .text(" at ")
      .text(file)
      .text(":")
      .i64(line)
      .text("\n")
      .flush();
  fj::board::semihost_exit(4);
}

[[noreturn]] void abort() {
  fj::board::semihost_write0("fatal: abort\n");
  fj::board::semihost_exit(5);
}

// A pure virtual called through a half-built or destroyed object (HAL interfaces are virtual).
[[noreturn]] void __cxa_pure_virtual() {
  fj::board::semihost_write0("fatal: pure virtual call\n");
  fj::board::semihost_exit(6);
}

}  // extern "C"
