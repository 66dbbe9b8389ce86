/* savgs_samples.h: the SAVGS sample types and constants, for C and C++.
 *
 * Generated from the declarations in ipc-types/src/lib.rs by
 *   cargo run --release -p savgs-ipc-types --bin savgs-gen-samples
 * Do not edit: a test fails when this file differs from what that writes.
 *
 * Every struct has the layout of the Rust #[repr(C)] type of the same name,
 * without implicit padding (the assertions at the end check it). Per-corner
 * arrays are indexed FL FR RL RR (SAVGS_CORNER_FL ...). */
#ifndef SAVGS_SAMPLES_H
#define SAVGS_SAMPLES_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The protocol version every Header carries. */
/* Bumped whenever the layout or meaning of any sample changes. */
#define SAVGS_PROTOCOL_VERSION 7u

/* Corner indices of every per-corner array ([T; 4] fields), and of
 * SenderId::drive. */
#define SAVGS_CORNER_FL 0u
#define SAVGS_CORNER_FR 1u
#define SAVGS_CORNER_RL 2u
#define SAVGS_CORNER_RR 3u

/* How a link was driven (PlantSample::link_drive). */
/* PlantSample::link_drive code: the link is rigid at rotation 0. */
#define SAVGS_LINK_LOCKED 0u
/* PlantSample::link_drive code: a live drive's torque was applied. */
#define SAVGS_LINK_TORQUE 1u
/* PlantSample::link_drive code: no drive, unpowered gearbox friction only. */
#define SAVGS_LINK_UNPOWERED 2u

/* DriveSample::limit_flags bits. */
/* Sat B1: current magnitude limit (22a). */
#define SAVGS_LIMIT_CURRENT 1u
/* Sat B2: gearbox torque limit (22b). */
#define SAVGS_LIMIT_TORQUE 2u
/* Speed-limit feedback (23) non-zero. */
#define SAVGS_LIMIT_SPEED 4u
/* Modulation circle m <= 1 (24). */
#define SAVGS_LIMIT_VOLTAGE 8u
/* V_max reduced by the power limit (25). */
#define SAVGS_LIMIT_POWER 16u
/* Anti-windup of loop B held its integrator. */
#define SAVGS_LIMIT_B_WINDUP 32u

/* Event ids notified on the wake and inbox event services. */
/* A new plant, drive or reference sample. */
#define SAVGS_EVENT_ID_SAMPLE 1u
/* A new control sample (Start, Stop). */
#define SAVGS_EVENT_ID_CONTROL 2u
/* A new status sample. */
#define SAVGS_EVENT_ID_STATUS 3u

/* The corners' short names by corner index, as in the service names. */
#define SAVGS_CORNER_NAMES { "FL", "FR", "RL", "RR" }

/* The actor that sent a sample (Header::sender). */
typedef enum SavgsSenderId {
    SAVGS_SENDER_ID_PLANT = 1,
    SAVGS_SENDER_ID_DRIVE_FL = 10,
    SAVGS_SENDER_ID_DRIVE_FR = 11,
    SAVGS_SENDER_ID_DRIVE_RL = 12,
    SAVGS_SENDER_ID_DRIVE_RR = 13,
    SAVGS_SENDER_ID_SUPERVISOR = 20,
    SAVGS_SENDER_ID_LOGGER = 30,
    SAVGS_SENDER_ID_ORCHESTRATOR = 40,
} SavgsSenderId;

/* Life cycle of a process, as reported in StatusSample::state. */
typedef enum SavgsProcessState {
    /* Services are open; waiting for Start. */
    SAVGS_PROCESS_STATE_READY = 1,
    /* Stepping. */
    SAVGS_PROCESS_STATE_RUNNING = 2,
    /* Reached its last step or was told to stop; exits with code 0. */
    SAVGS_PROCESS_STATE_FINISHED = 3,
    /* Stopped on an error (StatusSample::error_code); exits non-zero. */
    SAVGS_PROCESS_STATE_FAILED = 4,
} SavgsProcessState;

/* Why a process failed, as reported in StatusSample::error_code. */
typedef enum SavgsErrorCode {
    SAVGS_ERROR_CODE_NONE = 0,
    /* The preset or manoeuvre could not be loaded. */
    SAVGS_ERROR_CODE_CONFIG = 1,
    /* An iceoryx2 node, service, port or sample operation failed. */
    SAVGS_ERROR_CODE_IPC = 2,
    /* The actor library rejected its parameters or failed to step. */
    SAVGS_ERROR_CODE_MODEL = 3,
    /* The plant's samples stopped arriving (drive, supervisor: deadline). */
    SAVGS_ERROR_CODE_PLANT_LOST = 4,
    /* The parent (orchestrator) died. */
    SAVGS_ERROR_CODE_PARENT_DIED = 5,
    /* A sample with a step the protocol cannot explain arrived. */
    SAVGS_ERROR_CODE_PROTOCOL = 6,
} SavgsErrorCode;

/* What the orchestrator asks of the processes (ControlSample::command). */
typedef enum SavgsCommand {
    /* Begin stepping (sent once every process reported ready). */
    SAVGS_COMMAND_START = 1,
    /* Stop now, report Finished and exit 0. */
    SAVGS_COMMAND_STOP = 2,
    /* The process ControlSample::source of incarnation
     * ControlSample::source_incarnation has died (the orchestrator saw it
     * exit): its samples will not come, so the plant takes its corner (or the
     * references) as lost at once instead of at the deadline. */
    SAVGS_COMMAND_SOURCE_LOST = 3,
} SavgsCommand;

/* Service and node names: printf formats whose first %s is the run id and
 * whose second %s, where there is one, a corner's short name (drive_state)
 * or the process (node). */
/* The plant's samples. Publish-subscribe of PlantSample. */
#define SAVGS_SERVICE_PLANT_STATE "savgs/%s/plant/state"
/* Each drive's samples. Publish-subscribe of DriveSample. */
#define SAVGS_SERVICE_DRIVE_STATE "savgs/%s/drive/%s/state"
/* The supervisor's references. Publish-subscribe of ReferenceSample. */
#define SAVGS_SERVICE_REFERENCE "savgs/%s/supervisor/reference"
/* Every process's status, to the orchestrator; the event of the same name
 * signals a new one. Publish-subscribe of StatusSample, and an event service. */
#define SAVGS_SERVICE_STATUS "savgs/%s/status"
/* The orchestrator's commands to every process. Publish-subscribe of
 * ControlSample. */
#define SAVGS_SERVICE_CONTROL "savgs/%s/control"
/* The plant (and the orchestrator, after a control sample) wakes the drives
 * and the supervisor (the logger polls). Event service. */
#define SAVGS_SERVICE_WAKE "savgs/%s/plant/wake"
/* The drives, the supervisor (and the orchestrator) wake the plant. Event
 * service. */
#define SAVGS_SERVICE_INBOX "savgs/%s/plant/inbox"
/* The handshake: every process's hello, and the orchestrator's.
 * Publish-subscribe of HelloSample. */
#define SAVGS_SERVICE_HELLO "savgs/%s/hello"
/* The node name of a process of the run. Node name. */
#define SAVGS_SERVICE_NODE "savgs/%s/%s"

/* iceoryx2 type names: a subscriber's payload must have this name, size and alignment. */
#define SAVGS_TYPE_NAME_HEADER "savgs::Header"
#define SAVGS_TYPE_NAME_PLANT_SAMPLE "savgs::PlantSample"
#define SAVGS_TYPE_NAME_DRIVE_SAMPLE "savgs::DriveSample"
#define SAVGS_TYPE_NAME_REFERENCE_SAMPLE "savgs::ReferenceSample"
#define SAVGS_TYPE_NAME_STATUS_SAMPLE "savgs::StatusSample"
#define SAVGS_TYPE_NAME_CONTROL_SAMPLE "savgs::ControlSample"
#define SAVGS_TYPE_NAME_HELLO_SAMPLE "savgs::Hello"

/* Who sent a sample. Size 40 bytes, alignment 8. */
typedef struct SavgsHeader {
    /* PROTOCOL_VERSION of the sender. */
    uint32_t protocol_version; /* offset 0 */
    /* SenderId as u32. */
    uint32_t sender; /* offset 4 */
    /* Starts at 1 and grows by one each time the orchestrator restarts the
     * sending process; a sample from an old incarnation is ignored. */
    uint32_t incarnation; /* offset 8 */
    uint32_t _pad; /* offset 12 */
    /* Actuator-period index the sample belongs to. */
    uint64_t step; /* offset 16 */
    /* Simulated time of step [s]. */
    double sim_time_s; /* offset 24 [s] */
    /* Wall-clock send time [ns since the Unix epoch]. Not a simulated value:
     * it differs between runs and is left out of bit-for-bit comparisons. */
    uint64_t send_time_ns; /* offset 32 [ns] */
} SavgsHeader;

/* The plant's state at the end of step header.step (savgs_plant::PlantOutput
 * field for field), plus how each link was driven during the period that led
 * to it. Per-corner arrays are indexed FL FR RL RR. Size 696 bytes, alignment
 * 8. */
typedef struct SavgsPlantSample {
    SavgsHeader header; /* offset 0 */
    /* Forward speed of the chassis [m/s]. */
    double speed_mps; /* offset 40 [m/s] */
    /* The manoeuvre's reference speed [m/s]. */
    double speed_ref_mps; /* offset 48 [m/s] */
    /* Longitudinal acceleration (sensor, chassis frame) [m/s^2]. */
    double ax_mps2; /* offset 56 [m/s^2] */
    /* Pitch, positive nose-up [rad]. */
    double pitch_rad; /* offset 64 [rad] */
    /* Pitch rate, positive nose-up [rad/s]. */
    double pitch_rate_rad_s; /* offset 72 [rad/s] */
    /* Roll, positive right side down [rad]. */
    double roll_rad; /* offset 80 [rad] */
    /* Heave of the CoM from static equilibrium, up [m]. */
    double heave_m; /* offset 88 [m] */
    /* Ground clearance at the front/rear ends of the underbody [m]. */
    double clearance_front_m; /* offset 96 [m] */
    double clearance_rear_m; /* offset 104 [m] */
    /* Ground clearance below the front/rear axles [m]. */
    double clearance_front_axle_m; /* offset 112 [m] */
    double clearance_rear_axle_m; /* offset 120 [m] */
    /* Driver commands, 0..1. */
    double throttle; /* offset 128 */
    double brake; /* offset 136 */
    /* Link rotation theta [rad]. */
    double link_angle_rad[4]; /* offset 144 [rad] */
    /* Link speed [rad/s]. */
    double link_speed_rad_s[4]; /* offset 176 [rad/s] */
    /* Link acceleration [rad/s^2]. */
    double link_accel_rad_s2[4]; /* offset 208 [rad/s^2] */
    /* Strut force, positive in compression [N]. */
    double strut_force_n[4]; /* offset 240 [N] */
    /* Strut length [m]. */
    double strut_length_m[4]; /* offset 272 [m] */
    /* Vertical tire load [N]. */
    double tire_load_n[4]; /* offset 304 [N] */
    /* Lower wishbone angle [rad]. */
    double wishbone_angle_rad[4]; /* offset 336 [rad] */
    /* Wheel spin speed [rad/s]. */
    double wheel_speed_rad_s[4]; /* offset 368 [rad/s] */
    /* Longitudinal tire force, positive forward [N]. */
    double tire_fx_n[4]; /* offset 400 [N] */
    /* Installation ratio dl_SD/dz_I [-]. */
    double installation_ratio[4]; /* offset 432 [-] */
    /* Actuator work on the link since t = 0 [J]. */
    double link_port_work_j[4]; /* offset 464 [J] */
    /* Energy ledger of the plant (eq. 26) [J]; see savgs_plant::PlantEnergy. */
    double energy_engine_in_j; /* offset 496 [J] */
    double energy_link_port_in_j; /* offset 504 [J] */
    double energy_aero_out_j; /* offset 512 [J] */
    double energy_tire_slip_out_j; /* offset 520 [J] */
    double energy_strut_damper_out_j; /* offset 528 [J] */
    double energy_tire_radial_damping_out_j; /* offset 536 [J] */
    double energy_differential_out_j; /* offset 544 [J] */
    double energy_brakes_out_j; /* offset 552 [J] */
    double energy_unpowered_link_friction_out_j; /* offset 560 [J] */
    double energy_tire_rolling_out_j; /* offset 568 [J] */
    double energy_link_lock_out_j; /* offset 576 [J] */
    double energy_kinetic_j; /* offset 584 [J] */
    double energy_gravitational_j; /* offset 592 [J] */
    double energy_spring_j; /* offset 600 [J] */
    double energy_error_j; /* offset 608 [J] */
    /* How each link was driven during the period ending at this sample:
     * LINK_LOCKED, LINK_TORQUE or LINK_UNPOWERED. */
    uint32_t link_drive[4]; /* offset 616 */
    /* Incarnation of the drive whose torque was applied (0: none). */
    uint32_t drive_incarnation[4]; /* offset 632 */
    /* 1 if the drives are to use the supervisor's reference of step step -
     * supervisor_delay_steps (the plant received it in time, or the step is
     * before the delay, when the reference is 0); 0 if the plant declared it
     * lost, so that every drive uses None for it. With a delay of 0 the plant
     * cannot know yet: always 1, each drive applies its own deadline. */
    uint32_t reference_valid; /* offset 648 */
    uint32_t _pad; /* offset 652 */
    /* The torque applied over that period [N m] (0 unless LINK_TORQUE). */
    double link_torque_nm[4]; /* offset 656 [N m] */
    /* Real-time mode: how late the plant woke for this step's period, the
     * overshoot of clock_nanosleep(TIMER_ABSTIME) past t0 + k * period, or the
     * overrun if the previous step ran past it (what cyclictest measures for a
     * bare thread) [ns]. 0 in lock-step. */
    uint64_t wake_late_ns; /* offset 688 [ns] */
} SavgsPlantSample;

/* One drive's output for the period starting at plant step header.step
 * (savgs_drive::DriveOutput field for field), and the reference it got. Size
 * 320 bytes, alignment 8. */
typedef struct SavgsDriveSample {
    SavgsHeader header; /* offset 0 */
    /* Corner index, FL FR RL RR = 0..4. */
    uint32_t corner; /* offset 40 */
    /* Limits active at any substep of the period, bits of limit. */
    uint32_t limit_flags; /* offset 44 */
    /* 1 if the drive received a reference for this period, 0 if the supervisor
     * was lost (the drive ramps to 0). */
    uint32_t reference_valid; /* offset 48 */
    uint32_t _pad; /* offset 52 */
    /* The reference received [rad] (0 when not valid). */
    double reference_in_rad; /* offset 56 [rad] */
    /* Link torque for the period [N m]. */
    double link_torque_nm; /* offset 64 [N m] */
    /* The reference actually tracked (after ramps and Sat A) [rad]. */
    double reference_used_rad; /* offset 72 [rad] */
    /* End-of-period currents [A] and voltages [V]. */
    double i_d_a; /* offset 80 [A] */
    double i_q_a; /* offset 88 [A] */
    double i_dm_a; /* offset 96 [A] */
    double i_qm_a; /* offset 104 [A] */
    double v_d_v; /* offset 112 [V] */
    double v_q_v; /* offset 120 [V] */
    /* Modulation index [-]. */
    double modulation; /* offset 128 [-] */
    /* Mean DC power over the period, positive drawn [W]. */
    double dc_power_w; /* offset 136 [W] */
    /* Mean losses over the period [W]. */
    double bridge_loss_w; /* offset 144 [W] */
    double copper_loss_w; /* offset 152 [W] */
    double core_loss_w; /* offset 160 [W] */
    double stray_loss_w; /* offset 168 [W] */
    double mechanical_loss_w; /* offset 176 [W] */
    double gearbox_loss_w; /* offset 184 [W] */
    /* Motor speed at the end of the period [rad/s]. */
    double rotor_speed_rad_s; /* offset 192 [rad/s] */
    /* The drive's energy ledger since start [J]; see savgs_drive::DriveEnergy. */
    double energy_dc_in_j; /* offset 200 [J] */
    double energy_link_work_out_j; /* offset 208 [J] */
    double energy_bridge_loss_j; /* offset 216 [J] */
    double energy_copper_loss_j; /* offset 224 [J] */
    double energy_core_loss_j; /* offset 232 [J] */
    double energy_stray_loss_j; /* offset 240 [J] */
    double energy_mechanical_loss_j; /* offset 248 [J] */
    double energy_gearbox_loss_j; /* offset 256 [J] */
    double energy_magnetic_j; /* offset 264 [J] */
    double energy_error_j; /* offset 272 [J] */
    /* Largest modulation index of any substep of the period [-]. */
    double modulation_max; /* offset 280 [-] */
    /* Mean drive-side link power over the period [W]. */
    double link_power_w; /* offset 288 [W] */
    /* q-axis current reference after Sat B1, B2 and g [A]. */
    double i_qm_ref_a; /* offset 296 [A] */
    /* Current limit I_max in effect for the period [A]. */
    double current_limit_a; /* offset 304 [A] */
    /* Link torque limit in effect for the period [N m]. */
    double link_torque_limit_nm; /* offset 312 [N m] */
} SavgsDriveSample;

/* The supervisor's references computed from plant sample header.step
 * (savgs_supervisor::SupervisorOutput), per corner FL FR RL RR. Size 136
 * bytes, alignment 8. */
typedef struct SavgsReferenceSample {
    SavgsHeader header; /* offset 0 */
    /* Link reference theta* after Sat A [rad]. */
    double reference_rad[4]; /* offset 40 [rad] */
    /* The blend term f(a_x, th_off, th) [rad]. */
    double blend_rad[4]; /* offset 72 [rad] */
    /* Block A's pitch correction [rad]. */
    double delta_rad[4]; /* offset 104 [rad] */
} SavgsReferenceSample;

/* A process's health, published on the run's status service on every state
 * change and every status_period steps. Size 184 bytes, alignment 8. */
typedef struct SavgsStatusSample {
    SavgsHeader header; /* offset 0 */
    /* ProcessState as u32. */
    uint32_t state; /* offset 40 */
    /* ErrorCode as u32 (0 unless failed). */
    uint32_t error_code; /* offset 44 */
    /* Last step completed (the plant: last sample published; a drive or the
     * supervisor: last sample answered); u64::MAX before the first. */
    uint64_t last_step; /* offset 48 */
    /* Steps completed by this incarnation. */
    uint64_t steps_done; /* offset 56 */
    /* Real-time mode: periods whose sample (any source) missed the deadline. */
    uint64_t deadline_misses; /* offset 64 */
    /* Samples declared lost, by source: drives FL FR RL RR (plant), the
     * supervisor's reference (plant and drives). */
    uint64_t lost_drive_samples[4]; /* offset 72 */
    uint64_t lost_reference_samples; /* offset 104 */
    /* Samples that arrived after they were declared lost or missed, and
     * samples of an older incarnation; ignored. */
    uint64_t stale_samples; /* offset 112 */
    /* Times a wait ran past a deadline but the re-check found every sample in
     * (a stall of the whole VM, not a lost process). */
    uint64_t stall_rechecks; /* offset 120 */
    /* Longest wall-clock wait for the samples of one step [ns]. */
    uint64_t max_wait_ns; /* offset 128 [ns] */
    /* A drive or the supervisor: plant samples it found after a wait that
     * ended by its timeout, not by the plant's wake-up notification (the
     * notification was lost, or still on its way). In real time a follower
     * never sleeps past one period, since events can be lost
     * (docs/realtime.md); this counts how often that was needed. */
    uint64_t unnotified_samples; /* offset 136 */
    /* Real-time mode: periods the plant itself overran by a whole period (the
     * schedule was re-anchored). */
    uint64_t overruns; /* offset 144 */
    /* Lock-step plant: times the logger fell more than the back-pressure
     * window behind for a whole deadline (its streams get gaps). */
    uint64_t logger_waits_timed_out; /* offset 152 */
    /* Plant: the incarnation of each drive (FL FR RL RR) it last declared
     * lost, by deadline, watchdog or the orchestrator's report; 0 if none. The
     * orchestrator resets a process whose live incarnation is here. */
    uint32_t lost_drive_incarnation[4]; /* offset 160 */
    /* Plant: the supervisor's incarnation it last declared lost; 0 if none. */
    uint32_t lost_supervisor_incarnation; /* offset 176 */
    /* Lock-step plant: the logger's incarnation it last waited a whole
     * deadline for in vain (see logger_waits_timed_out); 0 if none. */
    uint32_t logger_stalled_incarnation; /* offset 180 */
} SavgsStatusSample;

/* A command from the orchestrator to every process of the run. Size 56 bytes,
 * alignment 8. */
typedef struct SavgsControlSample {
    SavgsHeader header; /* offset 0 */
    /* Command as u32. */
    uint32_t command; /* offset 40 */
    /* Command::SourceLost: the SenderId (as u32) of the dead process; 0
     * otherwise. */
    uint32_t source; /* offset 44 */
    /* Command::SourceLost: the incarnation that died; 0 otherwise. */
    uint32_t source_incarnation; /* offset 48 */
    uint32_t _pad; /* offset 52 */
} SavgsControlSample;

/* The handshake, on the run's hello service: every process publishes one
 * before it opens any other service of the run, and the orchestrator publishes
 * its own first. Its layout never changes, whatever PROTOCOL_VERSION says, and
 * it has no Header: two sides of different versions can always read each
 * other's and say which values differ (an external process is refused on a
 * mismatch). Size 40 bytes, alignment 4. */
typedef struct SavgsHelloSample {
    /* PROTOCOL_VERSION of the sender. */
    uint32_t protocol_version; /* offset 0 */
    /* SenderId as u32. */
    uint32_t sender; /* offset 4 */
    /* The sender's incarnation (1 for a process the orchestrator did not
     * start). */
    uint32_t incarnation; /* offset 8 */
    /* The sender's process id: the orchestrator watches a process it did not
     * start through it. */
    uint32_t pid; /* offset 12 */
    /* Size of the sender's Header, in bytes. */
    uint32_t header_size; /* offset 16 */
    /* Size of the sender's PlantSample, in bytes. */
    uint32_t plant_sample_size; /* offset 20 */
    /* Size of the sender's DriveSample, in bytes. */
    uint32_t drive_sample_size; /* offset 24 */
    /* Size of the sender's ReferenceSample, in bytes. */
    uint32_t reference_sample_size; /* offset 28 */
    /* Size of the sender's StatusSample, in bytes. */
    uint32_t status_sample_size; /* offset 32 */
    /* Size of the sender's ControlSample, in bytes. */
    uint32_t control_sample_size; /* offset 36 */
} SavgsHelloSample;

#ifdef __cplusplus
#define SAVGS_STATIC_ASSERT(c, m) static_assert(c, m)
#else
#define SAVGS_STATIC_ASSERT(c, m) _Static_assert(c, m)
#endif
SAVGS_STATIC_ASSERT(sizeof(SavgsHeader) == 40, "SavgsHeader: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsHeader, protocol_version) == 0, "SavgsHeader.protocol_version: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHeader, sender) == 4, "SavgsHeader.sender: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHeader, incarnation) == 8, "SavgsHeader.incarnation: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHeader, _pad) == 12, "SavgsHeader._pad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHeader, step) == 16, "SavgsHeader.step: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHeader, sim_time_s) == 24, "SavgsHeader.sim_time_s: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHeader, send_time_ns) == 32, "SavgsHeader.send_time_ns: offset");
SAVGS_STATIC_ASSERT(sizeof(SavgsPlantSample) == 696, "SavgsPlantSample: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, header) == 0, "SavgsPlantSample.header: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, speed_mps) == 40, "SavgsPlantSample.speed_mps: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, speed_ref_mps) == 48, "SavgsPlantSample.speed_ref_mps: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, ax_mps2) == 56, "SavgsPlantSample.ax_mps2: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, pitch_rad) == 64, "SavgsPlantSample.pitch_rad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, pitch_rate_rad_s) == 72, "SavgsPlantSample.pitch_rate_rad_s: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, roll_rad) == 80, "SavgsPlantSample.roll_rad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, heave_m) == 88, "SavgsPlantSample.heave_m: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, clearance_front_m) == 96, "SavgsPlantSample.clearance_front_m: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, clearance_rear_m) == 104, "SavgsPlantSample.clearance_rear_m: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, clearance_front_axle_m) == 112, "SavgsPlantSample.clearance_front_axle_m: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, clearance_rear_axle_m) == 120, "SavgsPlantSample.clearance_rear_axle_m: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, throttle) == 128, "SavgsPlantSample.throttle: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, brake) == 136, "SavgsPlantSample.brake: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, link_angle_rad) == 144, "SavgsPlantSample.link_angle_rad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, link_speed_rad_s) == 176, "SavgsPlantSample.link_speed_rad_s: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, link_accel_rad_s2) == 208, "SavgsPlantSample.link_accel_rad_s2: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, strut_force_n) == 240, "SavgsPlantSample.strut_force_n: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, strut_length_m) == 272, "SavgsPlantSample.strut_length_m: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, tire_load_n) == 304, "SavgsPlantSample.tire_load_n: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, wishbone_angle_rad) == 336, "SavgsPlantSample.wishbone_angle_rad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, wheel_speed_rad_s) == 368, "SavgsPlantSample.wheel_speed_rad_s: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, tire_fx_n) == 400, "SavgsPlantSample.tire_fx_n: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, installation_ratio) == 432, "SavgsPlantSample.installation_ratio: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, link_port_work_j) == 464, "SavgsPlantSample.link_port_work_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_engine_in_j) == 496, "SavgsPlantSample.energy_engine_in_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_link_port_in_j) == 504, "SavgsPlantSample.energy_link_port_in_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_aero_out_j) == 512, "SavgsPlantSample.energy_aero_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_tire_slip_out_j) == 520, "SavgsPlantSample.energy_tire_slip_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_strut_damper_out_j) == 528, "SavgsPlantSample.energy_strut_damper_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_tire_radial_damping_out_j) == 536, "SavgsPlantSample.energy_tire_radial_damping_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_differential_out_j) == 544, "SavgsPlantSample.energy_differential_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_brakes_out_j) == 552, "SavgsPlantSample.energy_brakes_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_unpowered_link_friction_out_j) == 560, "SavgsPlantSample.energy_unpowered_link_friction_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_tire_rolling_out_j) == 568, "SavgsPlantSample.energy_tire_rolling_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_link_lock_out_j) == 576, "SavgsPlantSample.energy_link_lock_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_kinetic_j) == 584, "SavgsPlantSample.energy_kinetic_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_gravitational_j) == 592, "SavgsPlantSample.energy_gravitational_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_spring_j) == 600, "SavgsPlantSample.energy_spring_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy_error_j) == 608, "SavgsPlantSample.energy_error_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, link_drive) == 616, "SavgsPlantSample.link_drive: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, drive_incarnation) == 632, "SavgsPlantSample.drive_incarnation: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, reference_valid) == 648, "SavgsPlantSample.reference_valid: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, _pad) == 652, "SavgsPlantSample._pad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, link_torque_nm) == 656, "SavgsPlantSample.link_torque_nm: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, wake_late_ns) == 688, "SavgsPlantSample.wake_late_ns: offset");
SAVGS_STATIC_ASSERT(sizeof(SavgsDriveSample) == 320, "SavgsDriveSample: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, header) == 0, "SavgsDriveSample.header: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, corner) == 40, "SavgsDriveSample.corner: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, limit_flags) == 44, "SavgsDriveSample.limit_flags: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, reference_valid) == 48, "SavgsDriveSample.reference_valid: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, _pad) == 52, "SavgsDriveSample._pad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, reference_in_rad) == 56, "SavgsDriveSample.reference_in_rad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, link_torque_nm) == 64, "SavgsDriveSample.link_torque_nm: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, reference_used_rad) == 72, "SavgsDriveSample.reference_used_rad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, i_d_a) == 80, "SavgsDriveSample.i_d_a: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, i_q_a) == 88, "SavgsDriveSample.i_q_a: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, i_dm_a) == 96, "SavgsDriveSample.i_dm_a: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, i_qm_a) == 104, "SavgsDriveSample.i_qm_a: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, v_d_v) == 112, "SavgsDriveSample.v_d_v: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, v_q_v) == 120, "SavgsDriveSample.v_q_v: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, modulation) == 128, "SavgsDriveSample.modulation: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, dc_power_w) == 136, "SavgsDriveSample.dc_power_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, bridge_loss_w) == 144, "SavgsDriveSample.bridge_loss_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, copper_loss_w) == 152, "SavgsDriveSample.copper_loss_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, core_loss_w) == 160, "SavgsDriveSample.core_loss_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, stray_loss_w) == 168, "SavgsDriveSample.stray_loss_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, mechanical_loss_w) == 176, "SavgsDriveSample.mechanical_loss_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, gearbox_loss_w) == 184, "SavgsDriveSample.gearbox_loss_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, rotor_speed_rad_s) == 192, "SavgsDriveSample.rotor_speed_rad_s: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, energy_dc_in_j) == 200, "SavgsDriveSample.energy_dc_in_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, energy_link_work_out_j) == 208, "SavgsDriveSample.energy_link_work_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, energy_bridge_loss_j) == 216, "SavgsDriveSample.energy_bridge_loss_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, energy_copper_loss_j) == 224, "SavgsDriveSample.energy_copper_loss_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, energy_core_loss_j) == 232, "SavgsDriveSample.energy_core_loss_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, energy_stray_loss_j) == 240, "SavgsDriveSample.energy_stray_loss_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, energy_mechanical_loss_j) == 248, "SavgsDriveSample.energy_mechanical_loss_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, energy_gearbox_loss_j) == 256, "SavgsDriveSample.energy_gearbox_loss_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, energy_magnetic_j) == 264, "SavgsDriveSample.energy_magnetic_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, energy_error_j) == 272, "SavgsDriveSample.energy_error_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, modulation_max) == 280, "SavgsDriveSample.modulation_max: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, link_power_w) == 288, "SavgsDriveSample.link_power_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, i_qm_ref_a) == 296, "SavgsDriveSample.i_qm_ref_a: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, current_limit_a) == 304, "SavgsDriveSample.current_limit_a: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, link_torque_limit_nm) == 312, "SavgsDriveSample.link_torque_limit_nm: offset");
SAVGS_STATIC_ASSERT(sizeof(SavgsReferenceSample) == 136, "SavgsReferenceSample: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsReferenceSample, header) == 0, "SavgsReferenceSample.header: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsReferenceSample, reference_rad) == 40, "SavgsReferenceSample.reference_rad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsReferenceSample, blend_rad) == 72, "SavgsReferenceSample.blend_rad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsReferenceSample, delta_rad) == 104, "SavgsReferenceSample.delta_rad: offset");
SAVGS_STATIC_ASSERT(sizeof(SavgsStatusSample) == 184, "SavgsStatusSample: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, header) == 0, "SavgsStatusSample.header: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, state) == 40, "SavgsStatusSample.state: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, error_code) == 44, "SavgsStatusSample.error_code: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, last_step) == 48, "SavgsStatusSample.last_step: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, steps_done) == 56, "SavgsStatusSample.steps_done: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, deadline_misses) == 64, "SavgsStatusSample.deadline_misses: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, lost_drive_samples) == 72, "SavgsStatusSample.lost_drive_samples: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, lost_reference_samples) == 104, "SavgsStatusSample.lost_reference_samples: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, stale_samples) == 112, "SavgsStatusSample.stale_samples: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, stall_rechecks) == 120, "SavgsStatusSample.stall_rechecks: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, max_wait_ns) == 128, "SavgsStatusSample.max_wait_ns: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, unnotified_samples) == 136, "SavgsStatusSample.unnotified_samples: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, overruns) == 144, "SavgsStatusSample.overruns: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, logger_waits_timed_out) == 152, "SavgsStatusSample.logger_waits_timed_out: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, lost_drive_incarnation) == 160, "SavgsStatusSample.lost_drive_incarnation: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, lost_supervisor_incarnation) == 176, "SavgsStatusSample.lost_supervisor_incarnation: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsStatusSample, logger_stalled_incarnation) == 180, "SavgsStatusSample.logger_stalled_incarnation: offset");
SAVGS_STATIC_ASSERT(sizeof(SavgsControlSample) == 56, "SavgsControlSample: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsControlSample, header) == 0, "SavgsControlSample.header: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsControlSample, command) == 40, "SavgsControlSample.command: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsControlSample, source) == 44, "SavgsControlSample.source: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsControlSample, source_incarnation) == 48, "SavgsControlSample.source_incarnation: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsControlSample, _pad) == 52, "SavgsControlSample._pad: offset");
SAVGS_STATIC_ASSERT(sizeof(SavgsHelloSample) == 40, "SavgsHelloSample: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsHelloSample, protocol_version) == 0, "SavgsHelloSample.protocol_version: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHelloSample, sender) == 4, "SavgsHelloSample.sender: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHelloSample, incarnation) == 8, "SavgsHelloSample.incarnation: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHelloSample, pid) == 12, "SavgsHelloSample.pid: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHelloSample, header_size) == 16, "SavgsHelloSample.header_size: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHelloSample, plant_sample_size) == 20, "SavgsHelloSample.plant_sample_size: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHelloSample, drive_sample_size) == 24, "SavgsHelloSample.drive_sample_size: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHelloSample, reference_sample_size) == 28, "SavgsHelloSample.reference_sample_size: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHelloSample, status_sample_size) == 32, "SavgsHelloSample.status_sample_size: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsHelloSample, control_sample_size) == 36, "SavgsHelloSample.control_sample_size: offset");
#undef SAVGS_STATIC_ASSERT

#ifdef __cplusplus
}
#endif

#endif /* SAVGS_SAMPLES_H */
