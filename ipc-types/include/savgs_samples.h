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
/* Speed-limit feedback g(M, w) (23) non-zero. */
#define SAVGS_LIMIT_SPEED 4u
/* Sat C1/C2: modulation circle m <= 1 (24). */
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
#define SAVGS_TYPE_NAME_CHASSIS_STATE "savgs::ChassisState"
#define SAVGS_TYPE_NAME_PLANT_ENERGY "savgs::PlantEnergy"
#define SAVGS_TYPE_NAME_PLANT_SAMPLE "savgs::PlantSample"
#define SAVGS_TYPE_NAME_DRIVE_ENERGY "savgs::DriveEnergy"
#define SAVGS_TYPE_NAME_DRIVE_PERIOD "savgs::DrivePeriod"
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

/* The chassis's state and the driver's commands at the end of a plant step:
 * savgs_plant::PlantOutput::chassis and PlantSample::chassis. Size 104 bytes,
 * alignment 8. */
typedef struct SavgsChassisState {
    /* Forward speed of the chassis [m/s]. */
    double speed_mps; /* offset 0 [m/s] */
    /* The manoeuvre's reference speed [m/s]. */
    double speed_ref_mps; /* offset 8 [m/s] */
    /* Longitudinal acceleration of the chassis (sensor, chassis frame)
     * [m/s^2]. */
    double ax_mps2; /* offset 16 [m/s^2] */
    /* Pitch angle, positive nose-up [rad]. */
    double pitch_rad; /* offset 24 [rad] */
    /* Pitch rate, positive nose-up [rad/s]. */
    double pitch_rate_rad_s; /* offset 32 [rad/s] */
    /* Roll angle, positive right side down [rad]. */
    double roll_rad; /* offset 40 [rad] */
    /* Heave of the chassis centre of mass from static equilibrium, up [m]. */
    double heave_m; /* offset 48 [m] */
    /* Ground clearance at the front and rear ends of the underbody [m]. */
    double clearance_front_m; /* offset 56 [m] */
    double clearance_rear_m; /* offset 64 [m] */
    /* Ground clearance of the underbody below the front and rear axles [m]. */
    double clearance_front_axle_m; /* offset 72 [m] */
    double clearance_rear_axle_m; /* offset 80 [m] */
    /* Driver commands (pedals), 0..1; the brake acting on the wheels lags the
     * brake pedal by the pressure build-up. */
    double throttle; /* offset 88 */
    double brake; /* offset 96 */
} SavgsChassisState;

/* The plant's energy ledger (paper eq. 26), every term integrated on its own
 * since t = 0 [J]: savgs_plant::PlantOutput::energy and PlantSample::energy.
 * The actuator drives keep their own ledger (DriveEnergy); the link port joins
 * the two. Size 120 bytes, alignment 8. */
typedef struct SavgsPlantEnergy {
    /* Engine work into the powertrain [J]. */
    double engine_in_j; /* offset 0 [J] */
    /* Actuator work into the four links (sum of the corners' port work) [J]. */
    double link_port_in_j; /* offset 8 [J] */
    /* Aerodynamic drag, tire slip, strut dampers, tire radial damping, the
     * differential and the brakes: heat since t = 0 [J]. */
    double aero_out_j; /* offset 16 [J] */
    double tire_slip_out_j; /* offset 24 [J] */
    double strut_damper_out_j; /* offset 32 [J] */
    double tire_radial_damping_out_j; /* offset 40 [J] */
    double differential_out_j; /* offset 48 [J] */
    double brakes_out_j; /* offset 56 [J] */
    /* Heat of unpowered actuators on their links: the safe state's electrical
     * braking (copper, resistor, iron), rotor friction and windage, and the
     * back-driven gearbox's loss [J]. */
    double unpowered_link_friction_out_j; /* offset 64 [J] */
    /* Tire rolling resistance [J]. */
    double tire_rolling_out_j; /* offset 72 [J] */
    /* Kinetic energy of a link that was moving when its drive switched to
     * Locked (the link is frozen where it is) [J]. */
    double link_lock_out_j; /* offset 80 [J] */
    /* Kinetic energy of all bodies, rotors included, now [J]. */
    double kinetic_j; /* offset 88 [J] */
    /* Gravitational potential energy of all bodies, now (0 at t = 0) [J]. */
    double gravitational_j; /* offset 96 [J] */
    /* Energy stored in struts, anti-roll bars and tire radial springs, now
     * [J]. */
    double spring_j; /* offset 104 [J] */
    /* E_err of eq. (26) for the plant alone: inputs - outputs - (E_sys(t) -
     * E_sys(0)) [J]. */
    double error_j; /* offset 112 [J] */
} SavgsPlantEnergy;

/* The plant's state at the end of step header.step (savgs_plant::PlantOutput:
 * the same chassis state and energy ledger, and its per-corner outputs as one
 * array per quantity), plus how each link was driven during the period that
 * led to it. Per-corner arrays are indexed FL FR RL RR. Size 696 bytes,
 * alignment 8. */
typedef struct SavgsPlantSample {
    SavgsHeader header; /* offset 0 */
    /* Chassis state and driver commands. */
    SavgsChassisState chassis; /* offset 40 */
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
    /* Energy ledger of the plant (eq. 26). */
    SavgsPlantEnergy energy; /* offset 496 */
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

/* The drive's energy ledger since start [J]: dc_in = link_work_out + bridge +
 * copper + core + stray + mechanical + gearbox + (magnetic - magnetic at
 * start). savgs_drive::DriveOutput's period.energy and DriveSample's. Size 80
 * bytes, alignment 8. */
typedef struct SavgsDriveEnergy {
    /* Energy drawn from the DC bus [J]. */
    double dc_in_j; /* offset 0 [J] */
    /* Work done on the link [J]. */
    double link_work_out_j; /* offset 8 [J] */
    /* Heat of the bridge, copper, core, stray, mechanical and gearbox losses
     * [J]. */
    double bridge_loss_j; /* offset 16 [J] */
    double copper_loss_j; /* offset 24 [J] */
    double core_loss_j; /* offset 32 [J] */
    double stray_loss_j; /* offset 40 [J] */
    double mechanical_loss_j; /* offset 48 [J] */
    double gearbox_loss_j; /* offset 56 [J] */
    /* Magnetic energy in the inductances now [J]. */
    double magnetic_j; /* offset 64 [J] */
    /* dc_in - everything else: the drive's own balance error [J]. */
    double error_j; /* offset 72 [J] */
} SavgsDriveEnergy;

/* What one drive computed for one actuator period:
 * savgs_drive::DriveOutput::period and DriveSample::period. Size 256 bytes,
 * alignment 8. */
typedef struct SavgsDrivePeriod {
    /* Link torque T_lss for the period, held by the plant over it [N m]. */
    double link_torque_nm; /* offset 0 [N m] */
    /* The reference actually tracked (after ramps and Sat A) [rad]. */
    double reference_used_rad; /* offset 8 [rad] */
    /* End-of-period currents [A] and voltages [V]. */
    double i_d_a; /* offset 16 [A] */
    double i_q_a; /* offset 24 [A] */
    double i_dm_a; /* offset 32 [A] */
    double i_qm_a; /* offset 40 [A] */
    double v_d_v; /* offset 48 [V] */
    double v_q_v; /* offset 56 [V] */
    /* Modulation index m = sqrt(m_d^2 + m_q^2) (24) [-]. */
    double modulation; /* offset 64 [-] */
    /* Mean DC bus power over the period, positive drawn from the bus [W]. */
    double dc_power_w; /* offset 72 [W] */
    /* Mean losses over the period [W]. */
    double bridge_loss_w; /* offset 80 [W] */
    double copper_loss_w; /* offset 88 [W] */
    double core_loss_w; /* offset 96 [W] */
    double stray_loss_w; /* offset 104 [W] */
    double mechanical_loss_w; /* offset 112 [W] */
    double gearbox_loss_w; /* offset 120 [W] */
    /* Motor speed at the end of the period [rad/s]. */
    double rotor_speed_rad_s; /* offset 128 [rad/s] */
    /* The drive's energy ledger since start. */
    SavgsDriveEnergy energy; /* offset 136 */
    /* Largest modulation index of any substep of the period (24) [-]. */
    double modulation_max; /* offset 216 [-] */
    /* Mean drive-side link power T_lss * w_link over the period (w_link
     * extrapolated) [W]. */
    double link_power_w; /* offset 224 [W] */
    /* The q-axis current reference i_qm* after Sat B1, B2 and g (23) [A]. */
    double i_qm_ref_a; /* offset 232 [A] */
    /* I_max of (22a) in effect for the period (blended) [A]. */
    double current_limit_a; /* offset 240 [A] */
    /* T_lss_max of (22b) in effect for the period (blended) [N m]. */
    double link_torque_limit_nm; /* offset 248 [N m] */
} SavgsDrivePeriod;

/* One drive's output for the period starting at plant step header.step
 * (savgs_drive::DriveOutput: its limit flags and its DrivePeriod), and the
 * reference it got. Size 320 bytes, alignment 8. */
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
    /* The drive's output for the period. */
    SavgsDrivePeriod period; /* offset 64 */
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
SAVGS_STATIC_ASSERT(sizeof(SavgsChassisState) == 104, "SavgsChassisState: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, speed_mps) == 0, "SavgsChassisState.speed_mps: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, speed_ref_mps) == 8, "SavgsChassisState.speed_ref_mps: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, ax_mps2) == 16, "SavgsChassisState.ax_mps2: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, pitch_rad) == 24, "SavgsChassisState.pitch_rad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, pitch_rate_rad_s) == 32, "SavgsChassisState.pitch_rate_rad_s: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, roll_rad) == 40, "SavgsChassisState.roll_rad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, heave_m) == 48, "SavgsChassisState.heave_m: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, clearance_front_m) == 56, "SavgsChassisState.clearance_front_m: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, clearance_rear_m) == 64, "SavgsChassisState.clearance_rear_m: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, clearance_front_axle_m) == 72, "SavgsChassisState.clearance_front_axle_m: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, clearance_rear_axle_m) == 80, "SavgsChassisState.clearance_rear_axle_m: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, throttle) == 88, "SavgsChassisState.throttle: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsChassisState, brake) == 96, "SavgsChassisState.brake: offset");
SAVGS_STATIC_ASSERT(sizeof(SavgsPlantEnergy) == 120, "SavgsPlantEnergy: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, engine_in_j) == 0, "SavgsPlantEnergy.engine_in_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, link_port_in_j) == 8, "SavgsPlantEnergy.link_port_in_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, aero_out_j) == 16, "SavgsPlantEnergy.aero_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, tire_slip_out_j) == 24, "SavgsPlantEnergy.tire_slip_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, strut_damper_out_j) == 32, "SavgsPlantEnergy.strut_damper_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, tire_radial_damping_out_j) == 40, "SavgsPlantEnergy.tire_radial_damping_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, differential_out_j) == 48, "SavgsPlantEnergy.differential_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, brakes_out_j) == 56, "SavgsPlantEnergy.brakes_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, unpowered_link_friction_out_j) == 64, "SavgsPlantEnergy.unpowered_link_friction_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, tire_rolling_out_j) == 72, "SavgsPlantEnergy.tire_rolling_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, link_lock_out_j) == 80, "SavgsPlantEnergy.link_lock_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, kinetic_j) == 88, "SavgsPlantEnergy.kinetic_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, gravitational_j) == 96, "SavgsPlantEnergy.gravitational_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, spring_j) == 104, "SavgsPlantEnergy.spring_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantEnergy, error_j) == 112, "SavgsPlantEnergy.error_j: offset");
SAVGS_STATIC_ASSERT(sizeof(SavgsPlantSample) == 696, "SavgsPlantSample: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, header) == 0, "SavgsPlantSample.header: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, chassis) == 40, "SavgsPlantSample.chassis: offset");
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
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, energy) == 496, "SavgsPlantSample.energy: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, link_drive) == 616, "SavgsPlantSample.link_drive: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, drive_incarnation) == 632, "SavgsPlantSample.drive_incarnation: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, reference_valid) == 648, "SavgsPlantSample.reference_valid: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, _pad) == 652, "SavgsPlantSample._pad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, link_torque_nm) == 656, "SavgsPlantSample.link_torque_nm: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsPlantSample, wake_late_ns) == 688, "SavgsPlantSample.wake_late_ns: offset");
SAVGS_STATIC_ASSERT(sizeof(SavgsDriveEnergy) == 80, "SavgsDriveEnergy: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveEnergy, dc_in_j) == 0, "SavgsDriveEnergy.dc_in_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveEnergy, link_work_out_j) == 8, "SavgsDriveEnergy.link_work_out_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveEnergy, bridge_loss_j) == 16, "SavgsDriveEnergy.bridge_loss_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveEnergy, copper_loss_j) == 24, "SavgsDriveEnergy.copper_loss_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveEnergy, core_loss_j) == 32, "SavgsDriveEnergy.core_loss_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveEnergy, stray_loss_j) == 40, "SavgsDriveEnergy.stray_loss_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveEnergy, mechanical_loss_j) == 48, "SavgsDriveEnergy.mechanical_loss_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveEnergy, gearbox_loss_j) == 56, "SavgsDriveEnergy.gearbox_loss_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveEnergy, magnetic_j) == 64, "SavgsDriveEnergy.magnetic_j: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveEnergy, error_j) == 72, "SavgsDriveEnergy.error_j: offset");
SAVGS_STATIC_ASSERT(sizeof(SavgsDrivePeriod) == 256, "SavgsDrivePeriod: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, link_torque_nm) == 0, "SavgsDrivePeriod.link_torque_nm: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, reference_used_rad) == 8, "SavgsDrivePeriod.reference_used_rad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, i_d_a) == 16, "SavgsDrivePeriod.i_d_a: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, i_q_a) == 24, "SavgsDrivePeriod.i_q_a: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, i_dm_a) == 32, "SavgsDrivePeriod.i_dm_a: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, i_qm_a) == 40, "SavgsDrivePeriod.i_qm_a: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, v_d_v) == 48, "SavgsDrivePeriod.v_d_v: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, v_q_v) == 56, "SavgsDrivePeriod.v_q_v: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, modulation) == 64, "SavgsDrivePeriod.modulation: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, dc_power_w) == 72, "SavgsDrivePeriod.dc_power_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, bridge_loss_w) == 80, "SavgsDrivePeriod.bridge_loss_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, copper_loss_w) == 88, "SavgsDrivePeriod.copper_loss_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, core_loss_w) == 96, "SavgsDrivePeriod.core_loss_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, stray_loss_w) == 104, "SavgsDrivePeriod.stray_loss_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, mechanical_loss_w) == 112, "SavgsDrivePeriod.mechanical_loss_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, gearbox_loss_w) == 120, "SavgsDrivePeriod.gearbox_loss_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, rotor_speed_rad_s) == 128, "SavgsDrivePeriod.rotor_speed_rad_s: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, energy) == 136, "SavgsDrivePeriod.energy: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, modulation_max) == 216, "SavgsDrivePeriod.modulation_max: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, link_power_w) == 224, "SavgsDrivePeriod.link_power_w: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, i_qm_ref_a) == 232, "SavgsDrivePeriod.i_qm_ref_a: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, current_limit_a) == 240, "SavgsDrivePeriod.current_limit_a: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDrivePeriod, link_torque_limit_nm) == 248, "SavgsDrivePeriod.link_torque_limit_nm: offset");
SAVGS_STATIC_ASSERT(sizeof(SavgsDriveSample) == 320, "SavgsDriveSample: size");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, header) == 0, "SavgsDriveSample.header: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, corner) == 40, "SavgsDriveSample.corner: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, limit_flags) == 44, "SavgsDriveSample.limit_flags: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, reference_valid) == 48, "SavgsDriveSample.reference_valid: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, _pad) == 52, "SavgsDriveSample._pad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, reference_in_rad) == 56, "SavgsDriveSample.reference_in_rad: offset");
SAVGS_STATIC_ASSERT(offsetof(SavgsDriveSample, period) == 64, "SavgsDriveSample.period: offset");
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
