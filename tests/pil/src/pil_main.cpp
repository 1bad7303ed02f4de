// Processor-in-the-loop image of the paper's arm: the paper scenario's controller in the
// image's scalar (float on M4F, double on M7) in FirmwareLoop, against the simulated drives,
// link encoders and plant (loop_image.hpp says how the run goes and what it prints).
//
// Compile-time selection (tests/pil/CMakeLists.txt): FJ_PIL_SCALAR, FJ_PIL_SCENARIO,
// FJ_PIL_DURATION_S, FJ_PIL_TRACE_TICKS.
#include <string_view>
#include <type_traits>

#include "controller_setup.hpp"
#include "loop_image.hpp"
#include "paper_scenarios.hpp"
#ifdef FJ_PIL_CIA402_BOOT_TABLES
#include FJ_PIL_CIA402_BOOT_TABLES
#endif

namespace {

using T = FJ_PIL_SCALAR;
using fj::Vec;
constexpr const fj::pil::ScenarioConfig& kScenario = fj::pil::FJ_PIL_SCENARIO;
using Setup = fj::pil::ControllerFor<T, kScenario.controller>;
using PlantModel = fj::TwoLinkPlanarArm<double>;
// The drives speak the scenario's protocol (CANSimple, or CiA 402), chosen at compile time.
constexpr bool kCia402 = kScenario.hardware.drive_protocol == fj::sim::DriveProtocol::kCia402;
using Drives = std::conditional_t<kCia402, fj::protocol::cia402::Cia402DriveBus<2>,
                                  fj::protocol::odrive::OdriveDriveBus<2>>;
using Image = fj::pil::LoopImage<Setup::type, Drives, PlantModel, FJ_PIL_TRACE_TICKS>;
static_assert(kScenario.hardware.ideal_wire(),
              "the PIL image models the ideal wire only (StaticCanBus): no bitrate, latency or loss");

// hardware.cia402_boot_bus: the drives boot from the tables fj-canopen-config made of the bus file
// and the drives' EDS, whose header (FJ_PIL_CIA402_BOOT_TABLES, host_sim/drives/) the image
// includes in place of the file; without it, from the default tables.
#ifdef FJ_PIL_CIA402_BOOT_TABLES
static_assert(kScenario.cia402_boot_bus != nullptr &&
                  std::string_view(kScenario.cia402_boot_bus) == fj::generated::kCanopenBusFile,
              "FJ_PIL_CIA402_BOOT_TABLES is the header of another bus file than the scenario's");
static_assert(fj::generated::kCanopenBootTables.size() == 2, "one boot table per joint");
#else
static_assert(kScenario.cia402_boot_bus == nullptr,
              "the scenario's hardware.cia402_boot_bus needs its boot tables' header (FJ_PIL_CIA402_BOOT_TABLES)");
#endif
fj::sim::FirmwarePathConfig<2> path_config() {
  fj::sim::FirmwarePathConfig<2> c =
      fj::sim::firmware_path_config<2>(kScenario.hardware, kScenario.period_s, kScenario.plant_substeps);
#ifdef FJ_PIL_CIA402_BOOT_TABLES
  for (std::size_t j = 0; j < 2; ++j)
    c.rig.cia402_boot_tables[j] = fj::protocol::cia402::to_bus_boot_table(fj::generated::kCanopenBootTables[j]);
#endif
  return c;
}
const fj::sim::FirmwarePathConfig<2> g_path = path_config();
Setup::type g_controller = Setup::make(kScenario);  // built by a static constructor
Image g_image(g_path, g_controller, fj::pil::systick_counts_for_period(kScenario.period_s));

}  // namespace

// The loop tick. Context: interrupt (SysTick).
extern "C" void SysTick_Handler() { g_image.tick(); }

int main() {
  const Image::Plant plant(fj::pil::build_model_double(kScenario), fj::sim::PlantOptions<double, 2>{});
  Image::State x0;
  x0.ql_rad << kScenario.ql0_rad[0], kScenario.ql0_rad[1];
  x0.dql_rad_s << kScenario.dql0_rad_s[0], kScenario.dql0_rad_s[1];
  x0.qm_rad = kScenario.qm0_static ? plant.static_motor_position(x0.ql_rad)
                                   : Vec<double, 2>(kScenario.qm0_rad[0], kScenario.qm0_rad[1]);
  x0.dqm_rad_s << kScenario.dqm0_rad_s[0], kScenario.dqm0_rad_s[1];
  return g_image.run(plant, x0, {kScenario.name, kScenario.period_s, FJ_PIL_DURATION_S});
}
