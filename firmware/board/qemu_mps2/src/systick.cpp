#include "fj/board/systick.hpp"

namespace fj::board {
namespace {

struct SysTickRegisters {
  volatile std::uint32_t ctrl;
  volatile std::uint32_t load;
  volatile std::uint32_t val;
  volatile const std::uint32_t calib;
};

constexpr std::uint32_t kCtrlEnable = 1u << 0;
constexpr std::uint32_t kCtrlTickInt = 1u << 1;
constexpr std::uint32_t kCtrlClkSourceCore = 1u << 2;

SysTickRegisters& systick() { return *reinterpret_cast<SysTickRegisters*>(kSysTickBase); }

}  // namespace

void systick_start(std::uint32_t counts_per_period) {
  auto& r = systick();
  r.ctrl = 0;
  r.load = (counts_per_period - 1u) & kSysTickMaxReload;
  r.val = 0;  // any write clears the counter; it reloads on the next clock
  auto* shpr3 = reinterpret_cast<volatile std::uint32_t*>(kShpr3Address);
  *shpr3 = *shpr3 & 0x00FF'FFFFu;  // SysTick priority 0
  r.ctrl = kCtrlEnable | kCtrlTickInt | kCtrlClkSourceCore;
}

void systick_stop() { systick().ctrl = 0; }

std::uint32_t systick_value() { return systick().val; }

bool systick_interrupt_pending() {
  constexpr std::uint32_t kIcsrPendStSet = 1u << 26;
  return (*reinterpret_cast<volatile const std::uint32_t*>(kIcsrAddress) & kIcsrPendStSet) != 0;
}

std::uint32_t systick_period_counts() { return systick().load + 1u; }

}  // namespace fj::board
