// Compiled with -fno-exceptions -fno-rtti and the strict warnings (never linked): every HAL and
// protocol header must build the way the firmware builds. Instantiates the templates so their
// bodies are checked too.
#include "fj/hal/call_contexts.hpp"
#include "fj/hal/can_bus.hpp"
#include "fj/hal/can_frame.hpp"
#include "fj/hal/drive.hpp"
#include "fj/hal/fault.hpp"
#include "fj/hal/io_result.hpp"
#include "fj/hal/multi_can_bus.hpp"
#include "fj/hal/sample.hpp"
#include "fj/hal/tick.hpp"
#include "fj/protocol/bus_layout.hpp"
#include "fj/protocol/canopen_abort_codes.hpp"
#include "fj/protocol/canopen_boot_sequence.hpp"
#include "fj/protocol/canopen_boot_table.hpp"
#include "fj/protocol/canopen_sdo.hpp"
#include "fj/protocol/canopen_sdo_client.hpp"
#include "fj/protocol/byte_order.hpp"
#include "fj/protocol/cia402.hpp"
#include "fj/protocol/cia402_drive_bus.hpp"
#include "fj/protocol/drive_conversion.hpp"
#include "fj/protocol/link_encoder_config.hpp"
#include "fj/protocol/link_encoder_frame.hpp"
#include "fj/protocol/odrive_cansimple.hpp"
#include "fj/protocol/odrive_drive_bus.hpp"
#include "fj/protocol/reject_counters.hpp"
#include "fj/protocol/reject_reason.hpp"
#include "fj/protocol/sequence_tracker.hpp"

namespace fj::protocol {

template class odrive::OdriveDriveBus<2>;
template class cia402::Cia402DriveBus<7>;
static_assert(hal::DriveBus<odrive::OdriveDriveBus<7>>);
static_assert(hal::DriveBus<cia402::Cia402DriveBus<2>>);
template struct DriveConversion<float>;
template struct DriveConversion<double>;

// Decoding is a constant expression: the whole path is constexpr, allocation-free.
static_assert(odrive::decode_encoder_estimates(*odrive::encode_encoder_estimates(1, {1.0f, 2.0f})).ok());

}  // namespace fj::protocol

template class fj::hal::MultiCanBus<4>;
