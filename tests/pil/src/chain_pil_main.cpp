// Processor-in-the-loop image of a serial arm from a URDF: the whole firmware loop (FirmwareLoop,
// CANSimple or CiA 402 drives, link encoders) with the paper's adaptive law on the generated arm
// (firmware/include/fj/robots/: the image parses nothing), against the simulated drives, link
// encoders and plant of the same arm (loop_image.hpp says how the run goes and what it prints).
// The arm, its elastic part, its move and the law's gains are tests/support/chain_cases.hpp's;
// the hardware is the firmware path's defaults (ideal wire, one bus). The host run it is compared
// with is the scenario FJ_CHAIN_SCENARIO (host_sim/scenarios/, the same values).
// With FJ_CHAIN_CIA402_BOOT_TABLES the drives are CiA 402 ones (iiwa14-adaptive-cia402's
// hardware: rated torque 500 mN m, 2^17 counts a motor turn, delay_compensation: predict) in
// factory defaults, and the loop boots them by SDO from that header's tables (fj-canopen-config's output for the scenario's bus
// file, host_sim/drives/; a unit test keeps it current).
//
// Compile-time selection (tests/pil/CMakeLists.txt):
//   FJ_CHAIN_DOF       3 (three_joint_arm) | 7 (lbr_iiwa14)
//   FJ_CHAIN_CIA402_BOOT_TABLES  absent: CANSimple; else the boot tables' header (a string)
//   FJ_CHAIN_IMPACT    defined: the collision monitor in the loop (the momentum observer at
//                      200 1/s, contact 2.5 N m, collision 5 N m, no reaction) and a 10 N m torque
//                      on joint 2 (index 1) from 0.5 s for 0.3 s (three_joint-impact's)
//   FJ_CHAIN_SCENARIO  the host scenario's name, for the summary
//   FJ_PIL_SCALAR, FJ_PIL_DURATION_S, FJ_PIL_TRACE_TICKS
#include <string_view>
#include <type_traits>

#include "chain_cases.hpp"
#include "fj/loop/delay_compensated_controller.hpp"
#include "fj/loop/delay_predictor.hpp"
#include "loop_image.hpp"
#ifdef FJ_CHAIN_CIA402_BOOT_TABLES
#include FJ_CHAIN_CIA402_BOOT_TABLES
#endif

namespace {

using T = FJ_PIL_SCALAR;
constexpr int N = FJ_CHAIN_DOF;
constexpr std::size_t kJoints = N;
constexpr double kPeriod_s = 1e-3;
constexpr int kPlantSubsteps = 10;  // the scenarios' control.plant_substeps

using Law = fj::AdaptiveController<fj::SerialChain<T, N>>;

#ifdef FJ_CHAIN_CIA402_BOOT_TABLES
using Drives = fj::protocol::cia402::Cia402DriveBus<kJoints>;
static_assert(fj::generated::kCanopenBootTables.size() == kJoints, "one boot table per joint");
static_assert(std::string_view(fj::generated::kCanopenBusFile) == "iiwa14-cia402.bus.yaml",
              "the tables of iiwa14-adaptive-cia402's bus file");

fj::sim::FirmwarePathConfig<kJoints> cia402_path() {
  fj::sim::HardwareParams<kJoints> h;
  h.drive_protocol = fj::sim::DriveProtocol::kCia402;
  h.cia402_rated_torque_mNm = 500;
  h.cia402_counts_per_rev = 131072;
  h.cia402_sdo_boot = true;
  h.delay_compensation = fj::DelayCompensation::kPredict;  // the motor feedback is one SYNC old
  fj::sim::FirmwarePathConfig<kJoints> c = fj::sim::firmware_path_config<kJoints>(h, kPeriod_s, kPlantSubsteps);
  for (std::size_t j = 0; j < kJoints; ++j)
    c.rig.cia402_boot_tables[j] = fj::protocol::cia402::to_bus_boot_table(fj::generated::kCanopenBootTables[j]);
  return c;
}
const fj::sim::FirmwarePathConfig<kJoints> g_path = cia402_path();
static_assert(std::is_same_v<T, double>, "the delay options are the path's doubles (the M7 image)");
// The law behind the transport-delay predictor (fj/loop/delay_compensated_controller.hpp), whose
// model is the law's nominal one, as fj-sim's firmware path builds it.
using Predictor = fj::DelayPredictor<fj::SerialChain<T, N>>;
using Controller = fj::DelayCompensatedController<Law, Predictor>;
#else
using Drives = fj::protocol::odrive::OdriveDriveBus<kJoints>;
const fj::sim::FirmwarePathConfig<kJoints> g_path =
    fj::sim::firmware_path_config<kJoints>(fj::sim::HardwareParams<kJoints>{}, kPeriod_s, kPlantSubsteps);
using Controller = Law;
#endif
#ifdef FJ_CHAIN_IMPACT
using Monitor = fj::InteractionMonitor<fj::SerialChain<T, N>>;
Monitor make_monitor() {
  Monitor::Options o;
  o.observer.gain_per_s.setConstant(T(200));
  o.observer.contact_threshold_Nm.setConstant(T(2.5));
  o.observer.collision_threshold_Nm.setConstant(T(5));
  o.observer.period_s = T(kPeriod_s);
  o.reaction = fj::CollisionReaction::kNone;
  return Monitor(fj::test::elastic_arm<T, N>(), o);
}
constexpr int kImpactJoint = 1;
constexpr double kImpactTorque_Nm = 10.0, kImpactStart_s = 0.5, kImpactDuration_s = 0.3;
#else
using Monitor = fj::NoInteraction;
constexpr int kImpactJoint = -1;
constexpr double kImpactTorque_Nm = 0.0, kImpactStart_s = 0.0, kImpactDuration_s = 0.0;
#endif
using Image = fj::pil::LoopImage<Controller, Drives, fj::SerialChain<double, N>, FJ_PIL_TRACE_TICKS, Monitor>;
Law g_law = fj::test::make_chain_adaptive<T, N>(T(kPeriod_s));  // built by a static constructor
#ifdef FJ_CHAIN_CIA402_BOOT_TABLES
Predictor g_predictor(fj::test::elastic_arm<T, N>(), g_path.delay, T(kPeriod_s));
Controller g_controller(g_law, g_predictor);
#else
Controller& g_controller = g_law;
#endif
Image g_image(g_path, g_controller, fj::pil::systick_counts_for_period(kPeriod_s));
#ifdef FJ_CHAIN_IMPACT
Monitor g_monitor = make_monitor();
#endif

}  // namespace

// The loop tick. Context: interrupt (SysTick).
extern "C" void SysTick_Handler() { g_image.tick(); }

int main() {
  const Image::Plant plant(fj::test::elastic_arm<double, N>(), fj::sim::PlantOptions<double, N>{});
  Image::State x0;  // at rest on the move's start, springs holding gravity (qm_rad: static)
  x0.ql_rad = fj::test::arm_move<double, N>().sample(0.0).q_rad;
  x0.dql_rad_s.setZero();
  x0.qm_rad = plant.static_motor_position(x0.ql_rad);
  x0.dqm_rad_s.setZero();
#ifdef FJ_CHAIN_IMPACT
  if (!g_monitor.valid()) return 1;
  g_image.take_interaction(g_monitor);
#endif
  return g_image.run(plant, x0, {FJ_CHAIN_SCENARIO, kPeriod_s, FJ_PIL_DURATION_S, kImpactJoint, kImpactTorque_Nm,
                                 kImpactStart_s, kImpactDuration_s});
}
