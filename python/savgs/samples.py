"""The SAVGS sample types and constants, as ctypes structures.

Generated from the declarations in ipc-types/src/lib.rs by
    cargo run --release -p savgs-ipc-types --bin savgs-gen-samples
Do not edit: a test fails when this file differs from what that writes.

Every structure has the layout of the Rust #[repr(C)] type of the same name, and its
type_name() is the Rust #[type_name]: iceoryx2 matches a payload by that name, its size
and its alignment. Per-corner arrays are indexed FL FR RL RR (CORNER_FL ...).
"""

import ctypes
import enum

# The protocol version every Header carries.
# Bumped whenever the layout or meaning of any sample changes.
PROTOCOL_VERSION = 7

# Corner indices of every per-corner array ([T; 4] fields), and of
# SenderId::drive.
CORNER_FL = 0
CORNER_FR = 1
CORNER_RL = 2
CORNER_RR = 3

# How a link was driven (PlantSample::link_drive).
# PlantSample::link_drive code: the link is rigid at rotation 0.
LINK_LOCKED = 0
# PlantSample::link_drive code: a live drive's torque was applied.
LINK_TORQUE = 1
# PlantSample::link_drive code: no drive, unpowered gearbox friction only.
LINK_UNPOWERED = 2

# DriveSample::limit_flags bits.
# Sat B1: current magnitude limit (22a).
LIMIT_CURRENT = 1
# Sat B2: gearbox torque limit (22b).
LIMIT_TORQUE = 2
# Speed-limit feedback g(M, w) (23) non-zero.
LIMIT_SPEED = 4
# Sat C1/C2: modulation circle m <= 1 (24).
LIMIT_VOLTAGE = 8
# V_max reduced by the power limit (25).
LIMIT_POWER = 16
# Anti-windup of loop B held its integrator.
LIMIT_B_WINDUP = 32

# Event ids notified on the wake and inbox event services.
# A new plant, drive or reference sample.
EVENT_ID_SAMPLE = 1
# A new control sample (Start, Stop).
EVENT_ID_CONTROL = 2
# A new status sample.
EVENT_ID_STATUS = 3

# The corners' short names by corner index, as in the service names.
CORNER_NAMES = ("FL", "FR", "RL", "RR")

# Service and node names: str.format patterns with {run_id} and, where present,
# {corner} (a name of CORNER_NAMES) or {who} (the process).
# The plant's samples. Publish-subscribe of PlantSample.
SERVICE_PLANT_STATE = "savgs/{run_id}/plant/state"
# Each drive's samples. Publish-subscribe of DriveSample.
SERVICE_DRIVE_STATE = "savgs/{run_id}/drive/{corner}/state"
# The supervisor's references. Publish-subscribe of ReferenceSample.
SERVICE_REFERENCE = "savgs/{run_id}/supervisor/reference"
# Every process's status, to the orchestrator; the event of the same name
# signals a new one. Publish-subscribe of StatusSample, and an event service.
SERVICE_STATUS = "savgs/{run_id}/status"
# The orchestrator's commands to every process. Publish-subscribe of
# ControlSample.
SERVICE_CONTROL = "savgs/{run_id}/control"
# The plant (and the orchestrator, after a control sample) wakes the drives
# and the supervisor (the logger polls). Event service.
SERVICE_WAKE = "savgs/{run_id}/plant/wake"
# The drives, the supervisor (and the orchestrator) wake the plant. Event
# service.
SERVICE_INBOX = "savgs/{run_id}/plant/inbox"
# The handshake: every process's hello, and the orchestrator's.
# Publish-subscribe of HelloSample.
SERVICE_HELLO = "savgs/{run_id}/hello"
# The node name of a process of the run. Node name.
SERVICE_NODE = "savgs/{run_id}/{who}"


class SenderId(enum.IntEnum):
    """The actor that sent a sample (Header::sender)."""

    PLANT = 1
    DRIVE_FL = 10
    DRIVE_FR = 11
    DRIVE_RL = 12
    DRIVE_RR = 13
    SUPERVISOR = 20
    LOGGER = 30
    ORCHESTRATOR = 40


class ProcessState(enum.IntEnum):
    """Life cycle of a process, as reported in StatusSample::state."""

    # Services are open; waiting for Start.
    READY = 1
    # Stepping.
    RUNNING = 2
    # Reached its last step or was told to stop; exits with code 0.
    FINISHED = 3
    # Stopped on an error (StatusSample::error_code); exits non-zero.
    FAILED = 4


class ErrorCode(enum.IntEnum):
    """Why a process failed, as reported in StatusSample::error_code."""

    NONE = 0
    # The preset or manoeuvre could not be loaded.
    CONFIG = 1
    # An iceoryx2 node, service, port or sample operation failed.
    IPC = 2
    # The actor library rejected its parameters or failed to step.
    MODEL = 3
    # The plant's samples stopped arriving (drive, supervisor: deadline).
    PLANT_LOST = 4
    # The parent (orchestrator) died.
    PARENT_DIED = 5
    # A sample with a step the protocol cannot explain arrived.
    PROTOCOL = 6


class Command(enum.IntEnum):
    """What the orchestrator asks of the processes (ControlSample::command)."""

    # Begin stepping (sent once every process reported ready).
    START = 1
    # Stop now, report Finished and exit 0.
    STOP = 2
    # The process ControlSample::source of incarnation
    # ControlSample::source_incarnation has died (the orchestrator saw it
    # exit): its samples will not come, so the plant takes its corner (or the
    # references) as lost at once instead of at the deadline.
    SOURCE_LOST = 3


class Header(ctypes.Structure):
    """Who sent a sample. Size 40 bytes, alignment 8."""

    _fields_ = [
        # PROTOCOL_VERSION of the sender.
        ("protocol_version", ctypes.c_uint32),  # offset 0
        # SenderId as u32.
        ("sender", ctypes.c_uint32),  # offset 4
        # Starts at 1 and grows by one each time the orchestrator restarts the
        # sending process; a sample from an old incarnation is ignored.
        ("incarnation", ctypes.c_uint32),  # offset 8
        ("_pad", ctypes.c_uint32),  # offset 12
        # Actuator-period index the sample belongs to.
        ("step", ctypes.c_uint64),  # offset 16
        # Simulated time of step [s].
        ("sim_time_s", ctypes.c_double),  # offset 24 [s]
        # Wall-clock send time [ns since the Unix epoch]. Not a simulated
        # value: it differs between runs and is left out of bit-for-bit
        # comparisons.
        ("send_time_ns", ctypes.c_uint64),  # offset 32 [ns]
    ]

    @staticmethod
    def type_name() -> str:
        return "savgs::Header"


class ChassisState(ctypes.Structure):
    """The chassis's state and the driver's commands at the end of a plant
    step: savgs_plant::PlantOutput::chassis and PlantSample::chassis. Size
    104 bytes, alignment 8.
    """

    _fields_ = [
        # Forward speed of the chassis [m/s].
        ("speed_mps", ctypes.c_double),  # offset 0 [m/s]
        # The manoeuvre's reference speed [m/s].
        ("speed_ref_mps", ctypes.c_double),  # offset 8 [m/s]
        # Longitudinal acceleration of the chassis (sensor, chassis frame)
        # [m/s^2].
        ("ax_mps2", ctypes.c_double),  # offset 16 [m/s^2]
        # Pitch angle, positive nose-up [rad].
        ("pitch_rad", ctypes.c_double),  # offset 24 [rad]
        # Pitch rate, positive nose-up [rad/s].
        ("pitch_rate_rad_s", ctypes.c_double),  # offset 32 [rad/s]
        # Roll angle, positive right side down [rad].
        ("roll_rad", ctypes.c_double),  # offset 40 [rad]
        # Heave of the chassis centre of mass from static equilibrium, up [m].
        ("heave_m", ctypes.c_double),  # offset 48 [m]
        # Ground clearance at the front and rear ends of the underbody [m].
        ("clearance_front_m", ctypes.c_double),  # offset 56 [m]
        ("clearance_rear_m", ctypes.c_double),  # offset 64 [m]
        # Ground clearance of the underbody below the front and rear axles
        # [m].
        ("clearance_front_axle_m", ctypes.c_double),  # offset 72 [m]
        ("clearance_rear_axle_m", ctypes.c_double),  # offset 80 [m]
        # Driver commands (pedals), 0..1; the brake acting on the wheels lags
        # the brake pedal by the pressure build-up.
        ("throttle", ctypes.c_double),  # offset 88
        ("brake", ctypes.c_double),  # offset 96
    ]

    @staticmethod
    def type_name() -> str:
        return "savgs::ChassisState"


class PlantEnergy(ctypes.Structure):
    """The plant's energy ledger (paper eq. 26), every term integrated on its
    own since t = 0 [J]: savgs_plant::PlantOutput::energy and
    PlantSample::energy. The actuator drives keep their own ledger
    (DriveEnergy); the link port joins the two. Size 120 bytes, alignment 8.
    """

    _fields_ = [
        # Engine work into the powertrain [J].
        ("engine_in_j", ctypes.c_double),  # offset 0 [J]
        # Actuator work into the four links (sum of the corners' port work)
        # [J].
        ("link_port_in_j", ctypes.c_double),  # offset 8 [J]
        # Aerodynamic drag, tire slip, strut dampers, tire radial damping, the
        # differential and the brakes: heat since t = 0 [J].
        ("aero_out_j", ctypes.c_double),  # offset 16 [J]
        ("tire_slip_out_j", ctypes.c_double),  # offset 24 [J]
        ("strut_damper_out_j", ctypes.c_double),  # offset 32 [J]
        ("tire_radial_damping_out_j", ctypes.c_double),  # offset 40 [J]
        ("differential_out_j", ctypes.c_double),  # offset 48 [J]
        ("brakes_out_j", ctypes.c_double),  # offset 56 [J]
        # Heat of unpowered actuators on their links: the safe state's
        # electrical braking (copper, resistor, iron), rotor friction and
        # windage, and the back-driven gearbox's loss [J].
        ("unpowered_link_friction_out_j", ctypes.c_double),  # offset 64 [J]
        # Tire rolling resistance [J].
        ("tire_rolling_out_j", ctypes.c_double),  # offset 72 [J]
        # Kinetic energy of a link that was moving when its drive switched to
        # Locked (the link is frozen where it is) [J].
        ("link_lock_out_j", ctypes.c_double),  # offset 80 [J]
        # Kinetic energy of all bodies, rotors included, now [J].
        ("kinetic_j", ctypes.c_double),  # offset 88 [J]
        # Gravitational potential energy of all bodies, now (0 at t = 0) [J].
        ("gravitational_j", ctypes.c_double),  # offset 96 [J]
        # Energy stored in struts, anti-roll bars and tire radial springs, now
        # [J].
        ("spring_j", ctypes.c_double),  # offset 104 [J]
        # E_err of eq. (26) for the plant alone: inputs - outputs - (E_sys(t)
        # - E_sys(0)) [J].
        ("error_j", ctypes.c_double),  # offset 112 [J]
    ]

    @staticmethod
    def type_name() -> str:
        return "savgs::PlantEnergy"


class PlantSample(ctypes.Structure):
    """The plant's state at the end of step header.step
    (savgs_plant::PlantOutput: the same chassis state and energy ledger, and
    its per-corner outputs as one array per quantity), plus how each link
    was driven during the period that led to it. Per-corner arrays are
    indexed FL FR RL RR. Size 696 bytes, alignment 8.
    """

    _fields_ = [
        ("header", Header),  # offset 0
        # Chassis state and driver commands.
        ("chassis", ChassisState),  # offset 40
        # Link rotation theta [rad].
        ("link_angle_rad", ctypes.c_double * 4),  # offset 144 [rad]
        # Link speed [rad/s].
        ("link_speed_rad_s", ctypes.c_double * 4),  # offset 176 [rad/s]
        # Link acceleration [rad/s^2].
        ("link_accel_rad_s2", ctypes.c_double * 4),  # offset 208 [rad/s^2]
        # Strut force, positive in compression [N].
        ("strut_force_n", ctypes.c_double * 4),  # offset 240 [N]
        # Strut length [m].
        ("strut_length_m", ctypes.c_double * 4),  # offset 272 [m]
        # Vertical tire load [N].
        ("tire_load_n", ctypes.c_double * 4),  # offset 304 [N]
        # Lower wishbone angle [rad].
        ("wishbone_angle_rad", ctypes.c_double * 4),  # offset 336 [rad]
        # Wheel spin speed [rad/s].
        ("wheel_speed_rad_s", ctypes.c_double * 4),  # offset 368 [rad/s]
        # Longitudinal tire force, positive forward [N].
        ("tire_fx_n", ctypes.c_double * 4),  # offset 400 [N]
        # Installation ratio dl_SD/dz_I [-].
        ("installation_ratio", ctypes.c_double * 4),  # offset 432 [-]
        # Actuator work on the link since t = 0 [J].
        ("link_port_work_j", ctypes.c_double * 4),  # offset 464 [J]
        # Energy ledger of the plant (eq. 26).
        ("energy", PlantEnergy),  # offset 496
        # How each link was driven during the period ending at this sample:
        # LINK_LOCKED, LINK_TORQUE or LINK_UNPOWERED.
        ("link_drive", ctypes.c_uint32 * 4),  # offset 616
        # Incarnation of the drive whose torque was applied (0: none).
        ("drive_incarnation", ctypes.c_uint32 * 4),  # offset 632
        # 1 if the drives are to use the supervisor's reference of step step -
        # supervisor_delay_steps (the plant received it in time, or the step
        # is before the delay, when the reference is 0); 0 if the plant
        # declared it lost, so that every drive uses None for it. With a delay
        # of 0 the plant cannot know yet: always 1, each drive applies its own
        # deadline.
        ("reference_valid", ctypes.c_uint32),  # offset 648
        ("_pad", ctypes.c_uint32),  # offset 652
        # The torque applied over that period [N m] (0 unless LINK_TORQUE).
        ("link_torque_nm", ctypes.c_double * 4),  # offset 656 [N m]
        # Real-time mode: how late the plant woke for this step's period, the
        # overshoot of clock_nanosleep(TIMER_ABSTIME) past t0 + k * period, or
        # the overrun if the previous step ran past it (what cyclictest
        # measures for a bare thread) [ns]. 0 in lock-step.
        ("wake_late_ns", ctypes.c_uint64),  # offset 688 [ns]
    ]

    @staticmethod
    def type_name() -> str:
        return "savgs::PlantSample"


class DriveEnergy(ctypes.Structure):
    """The drive's energy ledger since start [J]: dc_in = link_work_out +
    bridge + copper + core + stray + mechanical + gearbox + (magnetic -
    magnetic at start). savgs_drive::DriveOutput's period.energy and
    DriveSample's. Size 80 bytes, alignment 8.
    """

    _fields_ = [
        # Energy drawn from the DC bus [J].
        ("dc_in_j", ctypes.c_double),  # offset 0 [J]
        # Work done on the link [J].
        ("link_work_out_j", ctypes.c_double),  # offset 8 [J]
        # Heat of the bridge, copper, core, stray, mechanical and gearbox
        # losses [J].
        ("bridge_loss_j", ctypes.c_double),  # offset 16 [J]
        ("copper_loss_j", ctypes.c_double),  # offset 24 [J]
        ("core_loss_j", ctypes.c_double),  # offset 32 [J]
        ("stray_loss_j", ctypes.c_double),  # offset 40 [J]
        ("mechanical_loss_j", ctypes.c_double),  # offset 48 [J]
        ("gearbox_loss_j", ctypes.c_double),  # offset 56 [J]
        # Magnetic energy in the inductances now [J].
        ("magnetic_j", ctypes.c_double),  # offset 64 [J]
        # dc_in - everything else: the drive's own balance error [J].
        ("error_j", ctypes.c_double),  # offset 72 [J]
    ]

    @staticmethod
    def type_name() -> str:
        return "savgs::DriveEnergy"


class DrivePeriod(ctypes.Structure):
    """What one drive computed for one actuator period:
    savgs_drive::DriveOutput::period and DriveSample::period. Size 256
    bytes, alignment 8.
    """

    _fields_ = [
        # Link torque T_lss for the period, held by the plant over it [N m].
        ("link_torque_nm", ctypes.c_double),  # offset 0 [N m]
        # The reference actually tracked (after ramps and Sat A) [rad].
        ("reference_used_rad", ctypes.c_double),  # offset 8 [rad]
        # End-of-period currents [A] and voltages [V].
        ("i_d_a", ctypes.c_double),  # offset 16 [A]
        ("i_q_a", ctypes.c_double),  # offset 24 [A]
        ("i_dm_a", ctypes.c_double),  # offset 32 [A]
        ("i_qm_a", ctypes.c_double),  # offset 40 [A]
        ("v_d_v", ctypes.c_double),  # offset 48 [V]
        ("v_q_v", ctypes.c_double),  # offset 56 [V]
        # Modulation index m = sqrt(m_d^2 + m_q^2) (24) [-].
        ("modulation", ctypes.c_double),  # offset 64 [-]
        # Mean DC bus power over the period, positive drawn from the bus [W].
        ("dc_power_w", ctypes.c_double),  # offset 72 [W]
        # Mean losses over the period [W].
        ("bridge_loss_w", ctypes.c_double),  # offset 80 [W]
        ("copper_loss_w", ctypes.c_double),  # offset 88 [W]
        ("core_loss_w", ctypes.c_double),  # offset 96 [W]
        ("stray_loss_w", ctypes.c_double),  # offset 104 [W]
        ("mechanical_loss_w", ctypes.c_double),  # offset 112 [W]
        ("gearbox_loss_w", ctypes.c_double),  # offset 120 [W]
        # Motor speed at the end of the period [rad/s].
        ("rotor_speed_rad_s", ctypes.c_double),  # offset 128 [rad/s]
        # The drive's energy ledger since start.
        ("energy", DriveEnergy),  # offset 136
        # Largest modulation index of any substep of the period (24) [-].
        ("modulation_max", ctypes.c_double),  # offset 216 [-]
        # Mean drive-side link power T_lss * w_link over the period (w_link
        # extrapolated) [W].
        ("link_power_w", ctypes.c_double),  # offset 224 [W]
        # The q-axis current reference i_qm* after Sat B1, B2 and g (23) [A].
        ("i_qm_ref_a", ctypes.c_double),  # offset 232 [A]
        # I_max of (22a) in effect for the period (blended) [A].
        ("current_limit_a", ctypes.c_double),  # offset 240 [A]
        # T_lss_max of (22b) in effect for the period (blended) [N m].
        ("link_torque_limit_nm", ctypes.c_double),  # offset 248 [N m]
    ]

    @staticmethod
    def type_name() -> str:
        return "savgs::DrivePeriod"


class DriveSample(ctypes.Structure):
    """One drive's output for the period starting at plant step header.step
    (savgs_drive::DriveOutput: its limit flags and its DrivePeriod), and the
    reference it got. Size 320 bytes, alignment 8.
    """

    _fields_ = [
        ("header", Header),  # offset 0
        # Corner index, FL FR RL RR = 0..4.
        ("corner", ctypes.c_uint32),  # offset 40
        # Limits active at any substep of the period, bits of limit.
        ("limit_flags", ctypes.c_uint32),  # offset 44
        # 1 if the drive received a reference for this period, 0 if the
        # supervisor was lost (the drive ramps to 0).
        ("reference_valid", ctypes.c_uint32),  # offset 48
        ("_pad", ctypes.c_uint32),  # offset 52
        # The reference received [rad] (0 when not valid).
        ("reference_in_rad", ctypes.c_double),  # offset 56 [rad]
        # The drive's output for the period.
        ("period", DrivePeriod),  # offset 64
    ]

    @staticmethod
    def type_name() -> str:
        return "savgs::DriveSample"


class ReferenceSample(ctypes.Structure):
    """The supervisor's references computed from plant sample header.step
    (savgs_supervisor::SupervisorOutput), per corner FL FR RL RR. Size 136
    bytes, alignment 8.
    """

    _fields_ = [
        ("header", Header),  # offset 0
        # Link reference theta* after Sat A [rad].
        ("reference_rad", ctypes.c_double * 4),  # offset 40 [rad]
        # The blend term f(a_x, th_off, th) [rad].
        ("blend_rad", ctypes.c_double * 4),  # offset 72 [rad]
        # Block A's pitch correction [rad].
        ("delta_rad", ctypes.c_double * 4),  # offset 104 [rad]
    ]

    @staticmethod
    def type_name() -> str:
        return "savgs::ReferenceSample"


class StatusSample(ctypes.Structure):
    """A process's health, published on the run's status service on every state
    change and every status_period steps. Size 184 bytes, alignment 8.
    """

    _fields_ = [
        ("header", Header),  # offset 0
        # ProcessState as u32.
        ("state", ctypes.c_uint32),  # offset 40
        # ErrorCode as u32 (0 unless failed).
        ("error_code", ctypes.c_uint32),  # offset 44
        # Last step completed (the plant: last sample published; a drive or
        # the supervisor: last sample answered); u64::MAX before the first.
        ("last_step", ctypes.c_uint64),  # offset 48
        # Steps completed by this incarnation.
        ("steps_done", ctypes.c_uint64),  # offset 56
        # Real-time mode: periods whose sample (any source) missed the
        # deadline.
        ("deadline_misses", ctypes.c_uint64),  # offset 64
        # Samples declared lost, by source: drives FL FR RL RR (plant), the
        # supervisor's reference (plant and drives).
        ("lost_drive_samples", ctypes.c_uint64 * 4),  # offset 72
        ("lost_reference_samples", ctypes.c_uint64),  # offset 104
        # Samples that arrived after they were declared lost or missed, and
        # samples of an older incarnation; ignored.
        ("stale_samples", ctypes.c_uint64),  # offset 112
        # Times a wait ran past a deadline but the re-check found every sample
        # in (a stall of the whole VM, not a lost process).
        ("stall_rechecks", ctypes.c_uint64),  # offset 120
        # Longest wall-clock wait for the samples of one step [ns].
        ("max_wait_ns", ctypes.c_uint64),  # offset 128 [ns]
        # A drive or the supervisor: plant samples it found after a wait that
        # ended by its timeout, not by the plant's wake-up notification (the
        # notification was lost, or still on its way). In real time a follower
        # never sleeps past one period, since events can be lost
        # (docs/realtime.md); this counts how often that was needed.
        ("unnotified_samples", ctypes.c_uint64),  # offset 136
        # Real-time mode: periods the plant itself overran by a whole period
        # (the schedule was re-anchored).
        ("overruns", ctypes.c_uint64),  # offset 144
        # Lock-step plant: times the logger fell more than the back-pressure
        # window behind for a whole deadline (its streams get gaps).
        ("logger_waits_timed_out", ctypes.c_uint64),  # offset 152
        # Plant: the incarnation of each drive (FL FR RL RR) it last declared
        # lost, by deadline, watchdog or the orchestrator's report; 0 if none.
        # The orchestrator resets a process whose live incarnation is here.
        ("lost_drive_incarnation", ctypes.c_uint32 * 4),  # offset 160
        # Plant: the supervisor's incarnation it last declared lost; 0 if
        # none.
        ("lost_supervisor_incarnation", ctypes.c_uint32),  # offset 176
        # Lock-step plant: the logger's incarnation it last waited a whole
        # deadline for in vain (see logger_waits_timed_out); 0 if none.
        ("logger_stalled_incarnation", ctypes.c_uint32),  # offset 180
    ]

    @staticmethod
    def type_name() -> str:
        return "savgs::StatusSample"


class ControlSample(ctypes.Structure):
    """A command from the orchestrator to every process of the run. Size 56
    bytes, alignment 8.
    """

    _fields_ = [
        ("header", Header),  # offset 0
        # Command as u32.
        ("command", ctypes.c_uint32),  # offset 40
        # Command::SourceLost: the SenderId (as u32) of the dead process; 0
        # otherwise.
        ("source", ctypes.c_uint32),  # offset 44
        # Command::SourceLost: the incarnation that died; 0 otherwise.
        ("source_incarnation", ctypes.c_uint32),  # offset 48
        ("_pad", ctypes.c_uint32),  # offset 52
    ]

    @staticmethod
    def type_name() -> str:
        return "savgs::ControlSample"


class HelloSample(ctypes.Structure):
    """The handshake, on the run's hello service: every process publishes one
    before it opens any other service of the run, and the orchestrator
    publishes its own first. Its layout never changes, whatever
    PROTOCOL_VERSION says, and it has no Header: two sides of different
    versions can always read each other's and say which values differ (an
    external process is refused on a mismatch). Size 40 bytes, alignment 4.
    """

    _fields_ = [
        # PROTOCOL_VERSION of the sender.
        ("protocol_version", ctypes.c_uint32),  # offset 0
        # SenderId as u32.
        ("sender", ctypes.c_uint32),  # offset 4
        # The sender's incarnation (1 for a process the orchestrator did not
        # start).
        ("incarnation", ctypes.c_uint32),  # offset 8
        # The sender's process id: the orchestrator watches a process it did
        # not start through it.
        ("pid", ctypes.c_uint32),  # offset 12
        # Size of the sender's Header, in bytes.
        ("header_size", ctypes.c_uint32),  # offset 16
        # Size of the sender's PlantSample, in bytes.
        ("plant_sample_size", ctypes.c_uint32),  # offset 20
        # Size of the sender's DriveSample, in bytes.
        ("drive_sample_size", ctypes.c_uint32),  # offset 24
        # Size of the sender's ReferenceSample, in bytes.
        ("reference_sample_size", ctypes.c_uint32),  # offset 28
        # Size of the sender's StatusSample, in bytes.
        ("status_sample_size", ctypes.c_uint32),  # offset 32
        # Size of the sender's ControlSample, in bytes.
        ("control_sample_size", ctypes.c_uint32),  # offset 36
    ]

    @staticmethod
    def type_name() -> str:
        return "savgs::Hello"


# Every structure, the header first.
STRUCTURES = (Header, ChassisState, PlantEnergy, PlantSample, DriveEnergy, DrivePeriod, DriveSample, ReferenceSample, StatusSample, ControlSample, HelloSample)
