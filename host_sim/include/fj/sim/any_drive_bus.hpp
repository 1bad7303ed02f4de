#pragma once
// A hal::DriveBus whose protocol is chosen at run time (the scenario's hardware.drive_protocol),
// for host tools: one FirmwareLoop instantiation serves both protocols. A std::variant, so no
// heap and no virtual call; the MCU images name their protocol at compile time instead.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <variant>

#include "fj/hal/drive.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"
#include "fj/protocol/odrive_drive_bus.hpp"
#include "fj/sim/hardware_rig.hpp"

namespace fj::sim {

template <std::size_t N>
class AnyDriveBus {
 public:
  using CanSimple = protocol::odrive::OdriveDriveBus<N>;
  using Cia402 = protocol::cia402::Cia402DriveBus<N>;
  static constexpr std::size_t kDrives = N;
  static constexpr std::size_t kMaxFramesPerTick =
      std::max(CanSimple::kMaxFramesPerTick, Cia402::kMaxFramesPerTick);

  explicit AnyDriveBus(const CanSimple& b) : bus_(b) {}
  explicit AnyDriveBus(const Cia402& b) : bus_(b) {}

  // The drives of a rig's options, speaking its protocol.
  static AnyDriveBus for_rig(const HardwareRigOptions<N>& rig) {
    if (rig.drive_protocol == DriveProtocol::kCia402 && rig.cia402_sdo_boot)
      return AnyDriveBus(Cia402(rig.layout.drive_node_ids, rig.cia402, rig.cia402_boot_tables,
                                rig.cia402_boot_timeouts));
    if (rig.drive_protocol == DriveProtocol::kCia402)
      return AnyDriveBus(Cia402(rig.layout.drive_node_ids, rig.cia402));
    return AnyDriveBus(CanSimple(rig.layout.drive_node_ids));
  }

  DriveProtocol protocol() const {
    return std::holds_alternative<Cia402>(bus_) ? DriveProtocol::kCia402 : DriveProtocol::kCanSimple;
  }

  hal::DriveRx receive(const hal::CanFrame& f, Tick now) {
    return std::visit([&](auto& b) { return b.receive(f, now); }, bus_);
  }
  const Sample<hal::DriveFeedback>& feedback(std::size_t j) const {
    return std::visit([&](const auto& b) -> const Sample<hal::DriveFeedback>& { return b.feedback(j); }, bus_);
  }
  const Sample<hal::DriveStatus>& status(std::size_t j) const {
    return std::visit([&](const auto& b) -> const Sample<hal::DriveStatus>& { return b.status(j); }, bus_);
  }
  std::uint32_t transmit(const hal::DriveCommand<N>& cmd, Tick now,
                         hal::FrameBatch<kMaxFramesPerTick>& out) {
    return std::visit(
        [&](auto& b) {
          hal::FrameBatch<std::decay_t<decltype(b)>::kMaxFramesPerTick> own;
          const std::uint32_t refused = b.transmit(cmd, now, own);
          for (std::size_t i = 0; i < own.count; ++i) out.push(own.frames[i]);
          out.overflowed += own.overflowed;
          return refused;
        },
        bus_);
  }
  void forget_status() {
    std::visit([](auto& b) { b.forget_status(); }, bus_);
  }
  ConfigStatus config_status() const {
    return std::visit([](const auto& b) { return b.config_status(); }, bus_);
  }
  bool uses_id(std::uint32_t id) const {
    return std::visit([&](const auto& b) { return b.uses_id(id); }, bus_);
  }
  std::size_t joint_of_id(std::uint32_t id) const {
    return std::visit([&](const auto& b) { return b.joint_of_id(id); }, bus_);
  }
  // CiA 402 boot by SDO: drive j's boot sequence, or null (CANSimple, or no boot tables).
  const protocol::canopen::DriveBootSequence<protocol::cia402::kMaxBootWrites>* cia402_boot(std::size_t j) const {
    const auto* b = std::get_if<Cia402>(&bus_);
    return b != nullptr && b->sdo_boot() ? &b->boot(j) : nullptr;
  }

 private:
  std::variant<CanSimple, Cia402> bus_;
};

}  // namespace fj::sim
