#pragma once
// One simulated CANopen servo drive in cyclic synchronous torque (CiA 402 mode 10) on a CAN
// endpoint: a CiA 301 NMT slave with heartbeat producer and EMCY, flexjoint's fixed PDO mapping
// (fj/protocol/cia402.hpp, whose codec builds and checks every frame). The public shape is
// SimDrive's (sim_drive.hpp), so the hardware rig can hold either.
//
// Behaviour:
//   - NMT. Booted at start_us: the boot-up message (heartbeat 0x00) goes out once, at the first
//     publish_due() from then, and the node is pre-operational (heartbeats 0x7F every
//     heartbeat_period_us after it; 0 = no heartbeat, as 0x1017 = 0). NMT start (to this node
//     or node 0, all) -> operational (0x05); stop -> stopped (0x04); enter pre-operational;
//     reset node -> reboot at the frame's arrival; reset communication -> pre-operational and
//     a new boot-up message. Heartbeats go out in every NMT state, EMCY in pre-operational and
//     operational (in stopped it is counted as suppressed), PDOs only in operational: an RPDO1
//     received in another state is dropped (rpdos_not_operational), no TPDO is sent.
//     Leaving operational (stop, pre-operational, reset communication) takes the reaction of
//     abort connection option code 0x6007 = 2, disable voltage: operation enabled or quick stop
//     active -> switch on disabled, torque 0; the controlword is reset to 0 and a pending RPDO
//     dropped, so nothing stale is applied after a restart.
//   - SYNC (synchronous RPDO and TPDOs). In operational, at each received SYNC the drive
//     (a) applies the latest RPDO1 received since the previous SYNC (earlier ones are
//     rpdos_overwritten): its controlword drives the state machine once and its target torque
//     is held (zero-order hold) until the next applied RPDO; with no new RPDO nothing is
//     re-evaluated; (b) sends TPDO1 (statusword, torque actual = the applied motor torque in
//     per mille) then TPDO2 (position actual [counts], velocity actual [counts/s]) from the
//     motor state of the latest publish_due(). So the host sees a command's effect in the
//     TPDOs of the SYNC that applies it; an RPDO arriving after a SYNC waits for the next one.
//     Any EMCY the step raises (fault reset: 0x0000) goes out before the TPDOs.
//   - State machine (command_of(controlword, previous applied controlword)): switch on
//     disabled --shutdown--> ready to switch on --switch on--> switched on --enable operation-->
//     operation enabled; enable operation from ready to switch on goes straight to operation
//     enabled (3 + 4). Shutdown from switched on / operation enabled -> ready (6, 8); 0x07 in
//     operation enabled = disable operation -> switched on (5); disable voltage -> switch on
//     disabled from ready, switched on, operation enabled, quick stop active (7, 10, 9, 12);
//     quick stop from ready / switched on -> switch on disabled (7, 10), from operation enabled
//     -> quick stop active (11, torque 0 at once), which completes to switch on disabled at the
//     next SYNC (12; no transition 16 back). Fault: only a rising edge of bit 7 acts -> switch
//     on disabled (15), error code 0, EMCY 0x0000; bit 7 held set is no edge, and an edge
//     outside fault changes nothing. Not ready to switch on only while booting. Every other
//     command/state pair is no transition.
//   - Torque only in operation enabled: target per mille -> motor Nm by torque_scale (float,
//     as the codec), clipped to +-torque_limit_Nm (counted), held until the next applied RPDO.
//     In every other state the applied torque is 0 (an RPDO applied there counts as ignored).
//   - Faults: inject_error(code) and the RPDO timeout (rpdo_timeout_us > 0: in operation
//     enabled, no valid RPDO1 received for that long -> EMCY 0x8250, checked at each frame's
//     arrival and at each process_rx() call, as SimDrive's watchdog) send EMCY(code, error
//     register 0x1001 = generic | the class bit of the code) and enter fault reaction active,
//     torque 0 at once. Fault reaction active ignores the controlword, is reported by the TPDO1
//     of the next SYNC and completes to fault at the SYNC after that (the same pacing as quick
//     stop active; transients advance on SYNCs in every NMT state). A further error in fault
//     sends its EMCY and stays in fault. Only the fault reset edge leaves fault (or a reboot).
//   - Statusword = the state bits (statusword_of) | voltage enabled (bit 4: the simulated DC bus
//     is always up) | remote (bit 9), e.g. 0x0250 switch on disabled, 0x0237 operation enabled.
//   - Feedback: position = (q_m - joint_offset) * gear_ratio / 2 pi rev, velocity likewise, in
//     double (not through the float of DriveConversion's wire helpers), then counts by
//     encoder_scale (rounded, saturating at the int32 limits, where a real counter wraps).
//     A non-finite motor state sends no TPDO2 (feedback_not_finite).
//   - Frames read: NMT and SYNC (broadcast) and every 11-bit id with this node's node bits.
//     Those failing the codec's checks are counted by reason in rx_counters() and never
//     applied; a function on this node's id the drive does not consume (its own TPDOs, EMCY or
//     heartbeat from a clashing node, RPDO2..4, SDO) counts as kUnknownId (kRtr if a remote
//     request). Other nodes' frames, 29-bit and error frames are ignored without counting.
//   - While booting (after reboot() or NMT reset node, for boot_time_us) the drive is silent,
//     not ready to switch on, and discards every frame that arrived before the boot finished.
//   - Object dictionary and SDO server (CiA 301). The dictionary's table is
//     options.object_dictionary (by default the drive's own, fj/sim/sim_cia402_od.hpp, equal to
//     host_sim/drives/flexjoint_cia402_sim.eds). After every boot (and at NMT reset
//     communication, for the communication objects 0x1000-0x1FFF) the values are the table's
//     defaults, then, unless options.factory_defaults, the configuration docs/drives.md once
//     had users store with the vendor's tool: 0x6060 = 10, 0x1017 = heartbeat_period_us,
//     0x6076 = torque_scale, 0x1400 sub 5 = rpdo_timeout_us (kept in microseconds). SDO requests
//     (0x600 + node, DLC 8) are answered on 0x580 + node in pre-operational and operational
//     (not in stopped, nor while booting): expedited and segmented upload and download; block
//     transfers and unknown command specifiers abort 0x05040001, a segment with the wrong toggle
//     0x05030000, a segment outside a transfer 0x05040001, a segmented transfer idle for
//     sdo_timeout_us 0x05040000. Checks on a write, in order: the object (0x06020000 no object,
//     0x06090011 no sub-index), the access (0x06010002 read-only, const included; reading a
//     write-only object 0x06010001), the size (0x06070010), the EDS limits (0x06090031 too high,
//     0x06090032 too low), then what this drive implements (0x06090030 invalid value: a mode
//     other than 0 and 10, a PDO COB-ID other than the pre-defined one, a 29-bit COB-ID, or a
//     changed COB-ID of a valid PDO). PDO mapping follows CiA 301's procedure: a mapping object
//     is written only while its PDO is invalid (else 0x08000022), entries only while sub 0 is 0
//     (else 0x08000022); an entry must name a mappable object of the right direction and length
//     (0x06040041); sub 0 = n > 0 must make the mapping flexjoint's (else 0x06040043: this
//     drive implements one mapping per PDO, that of fj/protocol/cia402.hpp). A PDO is sent or
//     accepted only while its COB-ID is valid and its mapping is that one (else an RPDO counts
//     as rpdos_disabled); TPDOs go out at every n-th SYNC for transmission type n (1..240).
//     Writing 0x1017, 0x6076, 0x1400 sub 5 changes the heartbeat, the torque scale and the RPDO
//     timeout at once; writing 0x6040 steps the state machine as an applied RPDO does. Torque is
//     applied only in mode 10 (0x6060). 0x1001, 0x603F, 0x6041, 0x6061, 0x6064, 0x606C, 0x6077
//     read the drive's live values.
//   - Injected faults (options.faults): a wrong identity (0x1018 sub 2 reads the product code
//     + 1), one object read-only (its writes abort 0x06010002), a drive silent to SDO (requests
//     counted as sdo_ignored, never answered).
// Deterministic (times come from the caller, in microseconds; received frames' timestamp_ticks
// are their arrival times in us), heap-free and exception-free, for host and MCU images alike.
#include <cstdint>
#include <limits>
#include <span>

#include "fj/config_status.hpp"
#include "fj/hal/can_bus.hpp"
#include "fj/protocol/cia402.hpp"
#include "fj/protocol/drive_conversion.hpp"
#include "fj/protocol/reject_counters.hpp"
#include "fj/sim/canopen_od.hpp"
#include "fj/sim/sim_cia402_od.hpp"

namespace fj::sim {

// EMCY error codes (CiA 301 / 402) this drive raises on its own.
inline constexpr std::uint16_t kEmcyErrorReset = 0x0000;   // error reset / no error
inline constexpr std::uint16_t kEmcyRpdoTimeout = 0x8250;  // RPDO timeout

// Faults a scenario injects into one drive (faults.cia402_* keys).
struct SimCia402DriveFaults {
  bool wrong_identity = false;        // 0x1018 sub 2 reads kSimProductCode + 1 (another product)
  bool sdo_silent = false;            // SDO requests are never answered
  std::uint16_t read_only_index = 0;  // nonzero: writing (index, sub) aborts 0x06010002
  std::uint8_t read_only_subindex = 0;
};

struct SimCia402DriveOptions {
  // Motor rev per joint rev (and the joint offset): joint-side rad <-> motor rev, joint-side
  // Nm = motor Nm * gear_ratio. As SimDrive.
  protocol::DriveConversion<double> conversion{};
  protocol::cia402::TorqueScale torque_scale{1000};                  // rated torque 0x6076 [mN*m]
  protocol::cia402::EncoderScale encoder_scale{1u << 17};            // counts per motor rev
  double torque_limit_Nm = std::numeric_limits<double>::infinity();  // motor side, > 0
  std::uint32_t heartbeat_period_us = 100'000;  // producer heartbeat time 0x1017; 0: off
  std::uint32_t rpdo_timeout_us = 0;            // 0: off
  // Silence after reboot; as SimDrive, it only has to exceed the host's heartbeat timeout.
  std::uint32_t boot_time_us = 1'000'000;
  // The object dictionary's entries (kept by the caller, at most canopen::kMaxObjectEntries).
  std::span<const canopen::ObjectEntry> object_dictionary{canopen::kSimCia402Objects};
  // true: every boot starts from the dictionary's defaults only (heartbeat off, no mode, rated
  // torque 1000 mN m), as a drive reset to factory defaults or a spare: the master configures
  // it by SDO. false: heartbeat_period_us, torque_scale, rpdo_timeout_us and mode 10 are the
  // drive's stored parameters (see above).
  bool factory_defaults = false;
  std::uint32_t sdo_timeout_us = 1'000'000;  // a segmented SDO transfer idle this long aborts
  SimCia402DriveFaults faults{};

  ConfigStatus validate() const;
};

struct SimCia402DriveCounters {
  std::uint64_t bootups_sent = 0;
  std::uint64_t heartbeats_sent = 0;  // after the boot-up message
  std::uint64_t tpdo1_sent = 0;
  std::uint64_t tpdo2_sent = 0;
  std::uint64_t feedback_not_finite = 0;  // plant state not representable: no TPDO2
  std::uint64_t emcy_sent = 0;
  std::uint64_t emcy_suppressed = 0;  // raised while stopped or booting: not sent
  std::uint64_t tx_refused = 0;       // the endpoint's send() returned kBusy / kError
  std::uint64_t syncs_handled = 0;    // SYNCs received in operational
  std::uint64_t rpdos_applied = 0;
  std::uint64_t rpdos_overwritten = 0;      // superseded by a later RPDO before a SYNC
  std::uint64_t rpdos_not_operational = 0;  // valid, but NMT not operational: dropped
  std::uint64_t torque_commands_applied = 0;
  std::uint64_t torque_commands_clipped = 0;  // applied, at the limit
  std::uint64_t torque_commands_ignored = 0;  // applied RPDO, but not in operation enabled
  std::uint64_t rpdo_timeouts = 0;
  std::uint64_t errors_raised = 0;  // inject_error() calls and RPDO timeouts
  std::uint64_t frames_discarded_booting = 0;
  std::uint64_t rpdos_disabled = 0;   // RPDO1 while its COB-ID is invalid or its mapping not ours
  std::uint64_t sdo_requests = 0;     // answered (a confirmation or an abort)
  std::uint64_t sdo_aborts_sent = 0;  // of which aborts (the latest: last_sdo_abort())
  std::uint64_t sdo_ignored = 0;      // not answered: stopped, or faults.sdo_silent
  std::uint64_t sdo_writes = 0;       // objects written by SDO
};

class SimCia402Drive {
 public:
  // Talks on `can` (kept by reference; must outlive the drive) as CANopen node `node_id`
  // (1..127). Booted at `start_us`: switch on disabled, pre-operational, boot-up message due.
  // If options.validate() fails or the node id is out of range, config_status() names the
  // field and the drive is inert: not ready to switch on, sends nothing, reads nothing.
  SimCia402Drive(hal::CanBus& can, std::uint8_t node_id, const SimCia402DriveOptions& options,
                 std::uint64_t start_us = 0);

  // Drains the endpoint: handles every frame in arrival order at its arrival time
  // (timestamp_ticks, us), SYNCs included (state machine step and TPDOs), then runs the RPDO
  // timeout check at `now_us`.
  void process_rx(std::uint64_t now_us);

  // Records the joint-side motor angle and velocity (the plant's q_m, dq_m) that the next
  // SYNC's TPDO2 reports, and sends the boot-up message or a heartbeat if due at `now_us`. A
  // period missed by a coarse caller produces one frame, not a burst; the grid is kept.
  void publish_due(std::uint64_t now_us, double motor_angle_rad, double motor_velocity_rad_s);

  // ---- fault injection -------------------------------------------------------------------
  // Reboots now (the latest time seen by process_rx / publish_due): torque 0, fault and
  // objects cleared, silent and not ready to switch on for boot_time_us, then the boot-up
  // message and pre-operational.
  void reboot();
  // A drive fault: EMCY with `emcy_error_code`, fault reaction active, then fault (see above).
  void inject_error(std::uint16_t emcy_error_code);

  // ---- observation -----------------------------------------------------------------------
  const ConfigStatus& config_status() const { return config_; }
  std::uint8_t node_id() const { return node_id_; }
  protocol::cia402::State state() const { return state_; }
  protocol::cia402::NmtState nmt_state() const {
    return booting_ ? protocol::cia402::NmtState::kBootUp : nmt_;
  }
  std::uint16_t statusword() const;
  std::uint16_t error_code() const { return error_code_; }  // 0x603F: the latest fault's code
  bool booting() const { return booting_; }
  bool armed() const { return state_ == protocol::cia402::State::kOperationEnabled; }
  // What the motor applies now: motor side (clipped), and reflected to the joint.
  double applied_motor_torque_Nm() const { return armed() ? applied_motor_Nm_ : 0.0; }
  double applied_joint_torque_Nm() const {
    return applied_motor_torque_Nm() * options_.conversion.gear_ratio;
  }
  const protocol::RejectCounters& rx_counters() const { return rx_counters_; }
  const SimCia402DriveCounters& counters() const { return counters_; }
  const SimCia402DriveOptions& options() const { return options_; }
  const canopen::ObjectDictionary& object_dictionary() const { return od_; }
  // What an SDO upload of (index, sub) returns now (live values included); nullopt-like: false
  // if the entry is absent or not a number.
  bool read_object(std::uint16_t index, std::uint8_t sub, std::uint32_t& raw) const;
  std::uint32_t last_sdo_abort() const { return last_sdo_abort_; }
  std::uint32_t heartbeat_period_us() const { return heartbeat_period_us_; }
  std::uint32_t rpdo_timeout_us() const { return rpdo_timeout_us_; }
  std::int8_t mode_of_operation() const;
  bool rpdo1_enabled() const;  // COB-ID valid, flexjoint's mapping
  bool tpdo_enabled(int k) const;  // k = 0: TPDO1, 1: TPDO2

 private:
  void handle(const hal::CanFrame& f, std::uint64_t at_us);
  void on_nmt(const hal::CanFrame& f, std::uint64_t at_us);
  void on_sync(const hal::CanFrame& f);
  void on_rpdo1(const hal::CanFrame& f, std::uint64_t at_us);
  void apply_rpdo(const protocol::cia402::RxPdo1& p);
  void step(protocol::cia402::Command cmd);
  void send_tpdos();
  void leave_operational();
  void enter_fault(std::uint16_t code);
  void check_rpdo_timeout(std::uint64_t at_us);
  void reboot_at(std::uint64_t at_us);
  void finish_boot(std::uint64_t at_us);
  void observe_time(std::uint64_t now_us);
  void send_emcy(std::uint16_t code);
  void send(const hal::CanFrame& f);
  // Object dictionary and SDO server.
  void load_boot_values(bool communication_only);
  std::uint32_t live_value(int i) const;
  std::uint32_t write_object(int i, std::uint32_t raw);  // 0 or the abort code
  std::uint32_t write_mapping(int i, std::uint32_t raw);
  std::uint32_t write_cob_id(int i, std::uint32_t raw);
  bool pdo_enabled(std::uint16_t comm, std::uint16_t map, std::uint32_t cob_base,
                   const std::uint32_t (&mapping)[2]) const;
  void on_sdo(const hal::CanFrame& f, std::uint64_t at_us);
  void sdo_initiate_download(const hal::CanFrame& f);
  void sdo_download_segment(const hal::CanFrame& f);
  void sdo_initiate_upload(const hal::CanFrame& f);
  void sdo_upload_segment(const hal::CanFrame& f);
  void sdo_check_timeout(std::uint64_t at_us);
  void sdo_reply(const std::uint8_t (&data)[8]);
  void sdo_abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code);

  hal::CanBus* can_;
  std::uint8_t node_id_;
  SimCia402DriveOptions options_;
  ConfigStatus config_;
  protocol::cia402::State state_ = protocol::cia402::State::kSwitchOnDisabled;
  protocol::cia402::NmtState nmt_ = protocol::cia402::NmtState::kPreOperational;
  std::uint16_t error_code_ = 0;
  std::uint16_t controlword_ = 0;  // the latest applied (0x6040), for fault reset edges
  protocol::cia402::RxPdo1 pending_{};
  bool rpdo_pending_ = false;
  bool transient_synced_ = false;  // a SYNC has passed since entering the transient state
  double applied_motor_Nm_ = 0.0;
  double motor_angle_rad_ = 0.0;
  double motor_velocity_rad_s_ = 0.0;
  bool booting_ = false;
  bool bootup_pending_ = true;
  std::uint64_t boot_done_us_ = 0;
  std::uint64_t now_us_ = 0;
  std::uint64_t last_rpdo_us_ = 0;
  std::uint64_t next_heartbeat_us_ = 0;
  protocol::RejectCounters rx_counters_;
  SimCia402DriveCounters counters_;
  canopen::ObjectDictionary od_;
  std::uint32_t heartbeat_period_us_ = 0;
  std::uint32_t rpdo_timeout_us_ = 0;
  protocol::cia402::TorqueScale torque_scale_{1000};
  std::uint32_t tpdo_syncs_[2] = {0, 0};  // SYNCs since each TPDO was last sent
  std::uint32_t last_sdo_abort_ = 0;
  // The segmented SDO transfer in progress, if any.
  enum class SdoPhase : std::uint8_t { kIdle, kDownload, kUpload };
  SdoPhase sdo_phase_ = SdoPhase::kIdle;
  int sdo_entry_ = -1;
  std::uint16_t sdo_index_ = 0;
  std::uint8_t sdo_sub_ = 0;
  bool sdo_toggle_ = false;
  std::uint32_t sdo_size_ = 0;  // upload: total; download: indicated (0: not indicated)
  std::uint32_t sdo_done_ = 0;  // bytes transferred so far
  std::uint8_t sdo_buf_[4] = {};
  std::uint64_t sdo_last_us_ = 0;
};

}  // namespace fj::sim
