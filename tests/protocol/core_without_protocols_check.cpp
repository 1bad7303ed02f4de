// Compiled against fj_core alone (never linked): the firmware core must build without any drive
// protocol on its include path, so no core header can include one (hal/backends/ are reachable
// only from a composition root). Every core header is included; a header that pulled in
// odrive_cansimple.hpp or cia402.hpp would fail here with "No such file".
#include "fj/control/adaptive_controller.hpp"
#include "fj/control/adaptive_passivity_controller.hpp"
#include "fj/control/feedback_linearization_controller.hpp"
#include "fj/control/motor_pd_gravity_controller.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/control/passivity_based_controller.hpp"
#include "fj/control/rigid_computed_torque_controller.hpp"
#include "fj/control/singular_perturbation_controller.hpp"
#include "fj/control/torque_feedback_controller.hpp"
#include "fj/hal/drive.hpp"
#include "fj/loop/firmware_loop.hpp"
#include "fj/model/serial_chain.hpp"
#include "fj/trajectory/streamed_reference.hpp"

#if __has_include("fj/protocol/odrive_cansimple.hpp") || __has_include("fj/protocol/cia402.hpp")
#error "a drive protocol is on the firmware core's include path"
#endif
