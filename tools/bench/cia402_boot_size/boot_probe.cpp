// M4F code size of the boot by SDO: the entry points the CiA 402 bus calls per drive
// (start, on_bootup, on_sdo, step, the status's fault text), on the bus's table capacity.
#include "fj/protocol/canopen_boot_sequence.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"

using Seq = fj::protocol::canopen::DriveBootSequence<fj::protocol::cia402::kMaxBootWrites>;
extern Seq g_seq;
extern "C" {
void probe_start(fj::Tick now) { g_seq.start(now); }
void probe_bootup(fj::Tick now) { g_seq.on_bootup(now); }
void probe_sdo(const fj::hal::CanFrame& f, fj::Tick now) { g_seq.on_sdo(f, now); }
bool probe_step(fj::Tick now, fj::hal::CanFrame* out) {
  const auto f = g_seq.step(now);
  if (f) *out = *f;
  return f.has_value();
}
void probe_text(char* out) {
  const auto t = fj::protocol::canopen::format_boot_fault(g_seq.fault());
  for (std::size_t i = 0; i < t.size(); ++i) out[i] = t[i];
}
}
