//! Sample types exchanged by the SAVGS processes over iceoryx2.
//!
//! Every type is `#[repr(C)]`, `Copy`, fixed size, without pointers. With
//! the `iceoryx2` feature (enabled by savgs-shell, where the IPC lives) each
//! is also `ZeroCopySend`, with a stable `#[type_name("savgs::...")]` so that
//! every crate that links this one connects to the same services; without
//! it (the logger's library, readers of logs) the crate does not depend on
//! iceoryx2. Every sample
//! starts with a [`Header`], but for the handshake's [`HelloSample`], whose
//! layout never changes.
//!
//! Every sample also implements [`Columns`]: a flat, named list of its
//! values, which the logger writes as Parquet columns and the tests compare
//! bit for bit.
//!
//! Each sample is declared once, with `sample!` (see [`declare`]): column names come
//! from the field names, column types from the field types, units from the
//! name suffixes ([`declare::UNIT_SUFFIXES`]); compile-time assertions pin
//! every size, alignment and offset. The C header
//! `ipc-types/include/savgs_samples.h`, `docs/samples.md` and
//! `python/savgs/samples.py` are generated from the same declarations
//! ([`generate`]); regenerate them with
//! `cargo run --release -p savgs-ipc-types --bin savgs-gen-samples`.

#[macro_use]
pub mod declare;
pub mod generate;

pub use declare::{Described, Layout};
#[cfg(feature = "iceoryx2")]
use iceoryx2::prelude::ZeroCopySend;

constants! {
    /// The protocol version every [`Header`] carries.
    pub group PROTOCOL at "savgs_ipc_types" prefix "" {
        /// Bumped whenever the layout or meaning of any sample changes.
        pub const PROTOCOL_VERSION: u32 = 7;
    }
}

constants! {
    /// Corner indices of every per-corner array (`[T; 4]` fields), and of
    /// [`SenderId::drive`].
    pub group CORNERS at "savgs_ipc_types" prefix "" {
        pub const CORNER_FL: u32 = 0;
        pub const CORNER_FR: u32 = 1;
        pub const CORNER_RL: u32 = 2;
        pub const CORNER_RR: u32 = 3;
    }
}

/// The corners' short names, by corner index: in service names (`{corner}`)
/// and messages.
pub const CORNER_NAMES: [&str; 4] = ["FL", "FR", "RL", "RR"];

sample! {
    /// Who sent a sample.
    #[derive(Debug, Clone, Copy, PartialEq)]
    #[type_name("savgs::Header")]
    #[layout(size = 40, align = 8)]
    pub struct Header {
        /// [`PROTOCOL_VERSION`] of the sender.
        pub protocol_version: u32,
        /// [`SenderId`] as u32.
        pub sender: u32,
        /// Starts at 1 and grows by one each time the orchestrator restarts the
        /// sending process; a sample from an old incarnation is ignored.
        pub incarnation: u32,
        #[column(padding)]
        pub _pad: u32,
        /// Actuator-period index the sample belongs to.
        pub step: u64,
        /// Simulated time of `step` [s].
        pub sim_time_s: f64,
        /// Wall-clock send time [ns since the Unix epoch]. Not a simulated value:
        /// it differs between runs and is left out of bit-for-bit comparisons.
        #[column(nondeterministic)]
        pub send_time_ns: u64,
    }
}

enum_u32! {
    /// The actor that sent a sample ([`Header::sender`]).
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum SenderId {
        Plant = 1,
        DriveFL = 10,
        DriveFR = 11,
        DriveRL = 12,
        DriveRR = 13,
        Supervisor = 20,
        Logger = 30,
        Orchestrator = 40,
    }
}

/// One value of a flattened sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    F64(f64),
    U64(u64),
    U32(u32),
    Bool(bool),
}

/// The Parquet/Arrow type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnType {
    F64,
    U64,
    U32,
    Bool,
}

/// A column of a flattened sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// snake_case name with its unit where not obvious (`pitch_rad`).
    pub name: &'static str,
    pub ty: ColumnType,
    /// False for wall-clock columns (`send_time_ns`): they differ between
    /// runs of the same simulation and are left out of bit-for-bit checks.
    pub deterministic: bool,
}

/// A sample as a flat row of named columns.
pub trait Columns {
    /// The column list; the same for every sample of the type.
    fn columns() -> &'static [Column];
    /// The values, in the order of [`Columns::columns`]. `out` is cleared first.
    fn values(&self, out: &mut Vec<Value>);
}

impl Header {
    /// A header for `step` at simulated time `sim_time_s`; the send time is
    /// stamped by the shell just before sending.
    pub fn new(sender: SenderId, incarnation: u32, step: u64, sim_time_s: f64) -> Header {
        Header { protocol_version: PROTOCOL_VERSION, sender: sender as u32, incarnation, _pad: 0, step, sim_time_s, send_time_ns: 0 }
    }
}

impl SenderId {
    /// The drive of corner index `i` (FL FR RL RR = 0..4).
    pub fn drive(i: usize) -> Option<SenderId> {
        [SenderId::DriveFL, SenderId::DriveFR, SenderId::DriveRL, SenderId::DriveRR].get(i).copied()
    }

    /// Corner index of a drive, None for the other actors.
    pub fn corner_index(self) -> Option<usize> {
        match self {
            SenderId::DriveFL => Some(0),
            SenderId::DriveFR => Some(1),
            SenderId::DriveRL => Some(2),
            SenderId::DriveRR => Some(3),
            _ => None,
        }
    }

    /// Lower-case name used in messages: plant, drive FL, supervisor ...
    pub fn name(self) -> &'static str {
        match self {
            SenderId::Plant => "plant",
            SenderId::DriveFL => "drive FL",
            SenderId::DriveFR => "drive FR",
            SenderId::DriveRL => "drive RL",
            SenderId::DriveRR => "drive RR",
            SenderId::Supervisor => "supervisor",
            SenderId::Logger => "logger",
            SenderId::Orchestrator => "orchestrator",
        }
    }
}

constants! {
    /// How a link was driven ([`PlantSample::link_drive`]).
    pub group LINK_CODES at "savgs_ipc_types" prefix "" {
        /// `PlantSample::link_drive` code: the link is rigid at rotation 0.
        pub const LINK_LOCKED: u32 = 0;
        /// `PlantSample::link_drive` code: a live drive's torque was applied.
        pub const LINK_TORQUE: u32 = 1;
        /// `PlantSample::link_drive` code: no drive, unpowered gearbox friction only.
        pub const LINK_UNPOWERED: u32 = 2;
    }
}

sample! {
    /// The chassis's state and the driver's commands at the end of a plant
    /// step: `savgs_plant::PlantOutput::chassis` and [`PlantSample::chassis`].
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    #[type_name("savgs::ChassisState")]
    #[layout(size = 104, align = 8)]
    pub struct ChassisState {
        /// Forward speed of the chassis [m/s].
        pub speed_mps: f64,
        /// The manoeuvre's reference speed [m/s].
        pub speed_ref_mps: f64,
        /// Longitudinal acceleration of the chassis (sensor, chassis frame) [m/s^2].
        pub ax_mps2: f64,
        /// Pitch angle, positive nose-up [rad].
        pub pitch_rad: f64,
        /// Pitch rate, positive nose-up [rad/s].
        pub pitch_rate_rad_s: f64,
        /// Roll angle, positive right side down [rad].
        pub roll_rad: f64,
        /// Heave of the chassis centre of mass from static equilibrium, up [m].
        pub heave_m: f64,
        /// Ground clearance at the front and rear ends of the underbody [m].
        pub clearance_front_m: f64,
        pub clearance_rear_m: f64,
        /// Ground clearance of the underbody below the front and rear axles [m].
        pub clearance_front_axle_m: f64,
        pub clearance_rear_axle_m: f64,
        /// Driver commands (pedals), 0..1; the brake acting on the wheels lags
        /// the brake pedal by the pressure build-up.
        pub throttle: f64,
        pub brake: f64,
    }
}

sample! {
    /// The plant's energy ledger (paper eq. 26), every term integrated on its
    /// own since t = 0 [J]: `savgs_plant::PlantOutput::energy` and
    /// [`PlantSample::energy`]. The actuator drives keep their own ledger
    /// ([`DriveEnergy`]); the link port joins the two.
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    #[type_name("savgs::PlantEnergy")]
    #[layout(size = 120, align = 8)]
    pub struct PlantEnergy {
        /// Engine work into the powertrain [J].
        pub engine_in_j: f64,
        /// Actuator work into the four links (sum of the corners' port work) [J].
        pub link_port_in_j: f64,
        /// Aerodynamic drag, tire slip, strut dampers, tire radial damping, the
        /// differential and the brakes: heat since t = 0 [J].
        pub aero_out_j: f64,
        pub tire_slip_out_j: f64,
        pub strut_damper_out_j: f64,
        pub tire_radial_damping_out_j: f64,
        pub differential_out_j: f64,
        pub brakes_out_j: f64,
        /// Heat of unpowered actuators on their links: the safe state's
        /// electrical braking (copper, resistor, iron), rotor friction and
        /// windage, and the back-driven gearbox's loss [J].
        pub unpowered_link_friction_out_j: f64,
        /// Tire rolling resistance [J].
        pub tire_rolling_out_j: f64,
        /// Kinetic energy of a link that was moving when its drive switched to
        /// `Locked` (the link is frozen where it is) [J].
        pub link_lock_out_j: f64,
        /// Kinetic energy of all bodies, rotors included, now [J].
        pub kinetic_j: f64,
        /// Gravitational potential energy of all bodies, now (0 at t = 0) [J].
        pub gravitational_j: f64,
        /// Energy stored in struts, anti-roll bars and tire radial springs, now [J].
        pub spring_j: f64,
        /// E_err of eq. (26) for the plant alone: inputs - outputs - (E_sys(t) - E_sys(0)) [J].
        pub error_j: f64,
    }
}

sample! {
    /// The plant's state at the end of step `header.step` (`savgs_plant::PlantOutput`:
    /// the same chassis state and energy ledger, and its per-corner outputs as
    /// one array per quantity), plus how each link was driven during the
    /// period that led to it. Per-corner arrays are indexed FL FR RL RR.
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    #[type_name("savgs::PlantSample")]
    #[layout(size = 696, align = 8)]
    pub struct PlantSample {
        #[column(flatten)]
        pub header: Header,
        /// Chassis state and driver commands.
        #[column(flatten)]
        pub chassis: ChassisState,
        /// Link rotation theta [rad].
        pub link_angle_rad: [f64; 4],
        /// Link speed [rad/s].
        pub link_speed_rad_s: [f64; 4],
        /// Link acceleration [rad/s^2].
        pub link_accel_rad_s2: [f64; 4],
        /// Strut force, positive in compression [N].
        pub strut_force_n: [f64; 4],
        /// Strut length [m].
        pub strut_length_m: [f64; 4],
        /// Vertical tire load [N].
        pub tire_load_n: [f64; 4],
        /// Lower wishbone angle [rad].
        pub wishbone_angle_rad: [f64; 4],
        /// Wheel spin speed [rad/s].
        pub wheel_speed_rad_s: [f64; 4],
        /// Longitudinal tire force, positive forward [N].
        pub tire_fx_n: [f64; 4],
        /// Installation ratio dl_SD/dz_I [-].
        pub installation_ratio: [f64; 4],
        /// Actuator work on the link since t = 0 [J].
        pub link_port_work_j: [f64; 4],
        /// Energy ledger of the plant (eq. 26).
        #[column(flatten(prefix = "energy_"))]
        pub energy: PlantEnergy,
        /// How each link was driven during the period ending at this sample:
        /// [`LINK_LOCKED`], [`LINK_TORQUE`] or [`LINK_UNPOWERED`].
        pub link_drive: [u32; 4],
        /// Incarnation of the drive whose torque was applied (0: none).
        pub drive_incarnation: [u32; 4],
        /// 1 if the drives are to use the supervisor's reference of step
        /// `step - supervisor_delay_steps` (the plant received it in time, or
        /// the step is before the delay, when the reference is 0); 0 if the plant
        /// declared it lost, so that every drive uses `None` for it. With a delay
        /// of 0 the plant cannot know yet: always 1, each drive applies its own
        /// deadline.
        #[column(bool)]
        pub reference_valid: u32,
        #[column(padding)]
        pub _pad: u32,
        /// The torque applied over that period [N m] (0 unless `LINK_TORQUE`).
        pub link_torque_nm: [f64; 4],
        /// Real-time mode: how late the plant woke for this step's period, the
        /// overshoot of clock_nanosleep(TIMER_ABSTIME) past t0 + k * period, or
        /// the overrun if the previous step ran past it (what cyclictest
        /// measures for a bare thread) [ns]. 0 in lock-step.
        #[column(nondeterministic)]
        pub wake_late_ns: u64,
    }
}

/// `DriveSample::limit_flags` bits, and those of `savgs_drive::LimitFlags`
/// (which the drive library re-exports as `savgs_drive::limit`).
pub mod limit {
    constants! {
        /// `DriveSample::limit_flags` bits.
        pub group ALL at "savgs_ipc_types::limit" prefix "LIMIT_" {
            /// Sat B1: current magnitude limit (22a).
            pub const CURRENT: u32 = 1 << 0;
            /// Sat B2: gearbox torque limit (22b).
            pub const TORQUE: u32 = 1 << 1;
            /// Speed-limit feedback g(M, w) (23) non-zero.
            pub const SPEED: u32 = 1 << 2;
            /// Sat C1/C2: modulation circle m <= 1 (24).
            pub const VOLTAGE: u32 = 1 << 3;
            /// V_max reduced by the power limit (25).
            pub const POWER: u32 = 1 << 4;
            /// Anti-windup of loop B held its integrator.
            pub const B_WINDUP: u32 = 1 << 5;
        }
    }
}

sample! {
    /// The drive's energy ledger since start [J]:
    /// dc_in = link_work_out + bridge + copper + core + stray + mechanical +
    /// gearbox + (magnetic - magnetic at start). `savgs_drive::DriveOutput`'s
    /// `period.energy` and [`DriveSample`]'s.
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    #[type_name("savgs::DriveEnergy")]
    #[layout(size = 80, align = 8)]
    pub struct DriveEnergy {
        /// Energy drawn from the DC bus [J].
        pub dc_in_j: f64,
        /// Work done on the link [J].
        pub link_work_out_j: f64,
        /// Heat of the bridge, copper, core, stray, mechanical and gearbox losses [J].
        pub bridge_loss_j: f64,
        pub copper_loss_j: f64,
        pub core_loss_j: f64,
        pub stray_loss_j: f64,
        pub mechanical_loss_j: f64,
        pub gearbox_loss_j: f64,
        /// Magnetic energy in the inductances now [J].
        pub magnetic_j: f64,
        /// dc_in - everything else: the drive's own balance error [J].
        pub error_j: f64,
    }
}

sample! {
    /// What one drive computed for one actuator period:
    /// `savgs_drive::DriveOutput::period` and [`DriveSample::period`].
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    #[type_name("savgs::DrivePeriod")]
    #[layout(size = 256, align = 8)]
    pub struct DrivePeriod {
        /// Link torque T_lss for the period, held by the plant over it [N m].
        pub link_torque_nm: f64,
        /// The reference actually tracked (after ramps and Sat A) [rad].
        pub reference_used_rad: f64,
        /// End-of-period currents [A] and voltages [V].
        pub i_d_a: f64,
        pub i_q_a: f64,
        pub i_dm_a: f64,
        pub i_qm_a: f64,
        pub v_d_v: f64,
        pub v_q_v: f64,
        /// Modulation index m = sqrt(m_d^2 + m_q^2) (24) [-].
        pub modulation: f64,
        /// Mean DC bus power over the period, positive drawn from the bus [W].
        pub dc_power_w: f64,
        /// Mean losses over the period [W].
        pub bridge_loss_w: f64,
        pub copper_loss_w: f64,
        pub core_loss_w: f64,
        pub stray_loss_w: f64,
        pub mechanical_loss_w: f64,
        pub gearbox_loss_w: f64,
        /// Motor speed at the end of the period [rad/s].
        pub rotor_speed_rad_s: f64,
        /// The drive's energy ledger since start.
        #[column(flatten(prefix = "energy_"))]
        pub energy: DriveEnergy,
        /// Largest modulation index of any substep of the period (24) [-].
        pub modulation_max: f64,
        /// Mean drive-side link power T_lss * w_link over the period (w_link
        /// extrapolated) [W].
        pub link_power_w: f64,
        /// The q-axis current reference i_qm* after Sat B1, B2 and g (23) [A].
        pub i_qm_ref_a: f64,
        /// I_max of (22a) in effect for the period (blended) [A].
        pub current_limit_a: f64,
        /// T_lss_max of (22b) in effect for the period (blended) [N m].
        pub link_torque_limit_nm: f64,
    }
}

sample! {
    /// One drive's output for the period starting at plant step `header.step`
    /// (`savgs_drive::DriveOutput`: its limit flags and its [`DrivePeriod`]),
    /// and the reference it got.
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    #[type_name("savgs::DriveSample")]
    #[layout(size = 320, align = 8)]
    pub struct DriveSample {
        #[column(flatten)]
        pub header: Header,
        /// Corner index, FL FR RL RR = 0..4.
        pub corner: u32,
        /// Limits active at any substep of the period, bits of [`limit`].
        #[column(bits(
            limit_current = limit::CURRENT,
            limit_torque = limit::TORQUE,
            limit_speed = limit::SPEED,
            limit_voltage = limit::VOLTAGE,
            limit_power = limit::POWER,
            limit_b_windup = limit::B_WINDUP,
        ))]
        pub limit_flags: u32,
        /// 1 if the drive received a reference for this period, 0 if the
        /// supervisor was lost (the drive ramps to 0).
        #[column(bool)]
        pub reference_valid: u32,
        #[column(padding)]
        pub _pad: u32,
        /// The reference received [rad] (0 when not valid).
        pub reference_in_rad: f64,
        /// The drive's output for the period.
        #[column(flatten)]
        pub period: DrivePeriod,
    }
}

sample! {
    /// The supervisor's references computed from plant sample `header.step`
    /// (`savgs_supervisor::SupervisorOutput`), per corner FL FR RL RR.
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    #[type_name("savgs::ReferenceSample")]
    #[layout(size = 136, align = 8)]
    pub struct ReferenceSample {
        #[column(flatten)]
        pub header: Header,
        /// Link reference theta* after Sat A [rad].
        pub reference_rad: [f64; 4],
        /// The blend term f(a_x, th_off, th) [rad].
        pub blend_rad: [f64; 4],
        /// Block A's pitch correction [rad].
        pub delta_rad: [f64; 4],
    }
}

enum_u32! {
    /// Life cycle of a process, as reported in [`StatusSample::state`].
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum ProcessState {
        /// Services are open; waiting for Start.
        Ready = 1,
        /// Stepping.
        Running = 2,
        /// Reached its last step or was told to stop; exits with code 0.
        Finished = 3,
        /// Stopped on an error ([`StatusSample::error_code`]); exits non-zero.
        Failed = 4,
    }
}

impl ProcessState {
    /// Lower-case name used in messages; "unknown" for a value that is no
    /// state (a status never written says 0).
    pub fn name_of(v: u32) -> &'static str {
        match ProcessState::from_u32(v) {
            Some(ProcessState::Ready) => "ready",
            Some(ProcessState::Running) => "running",
            Some(ProcessState::Finished) => "finished",
            Some(ProcessState::Failed) => "failed",
            None => "unknown",
        }
    }
}

enum_u32! {
    /// Why a process failed, as reported in [`StatusSample::error_code`].
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum ErrorCode {
        None = 0,
        /// The preset or manoeuvre could not be loaded.
        Config = 1,
        /// An iceoryx2 node, service, port or sample operation failed.
        Ipc = 2,
        /// The actor library rejected its parameters or failed to step.
        Model = 3,
        /// The plant's samples stopped arriving (drive, supervisor: deadline).
        PlantLost = 4,
        /// The parent (orchestrator) died.
        ParentDied = 5,
        /// A sample with a step the protocol cannot explain arrived.
        Protocol = 6,
    }
}

sample! {
    /// A process's health, published on the run's status service on every state
    /// change and every `status_period` steps.
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    #[type_name("savgs::StatusSample")]
    #[layout(size = 184, align = 8)]
    pub struct StatusSample {
        #[column(flatten)]
        pub header: Header,
        /// [`ProcessState`] as u32.
        pub state: u32,
        /// [`ErrorCode`] as u32 (0 unless failed).
        pub error_code: u32,
        /// Last step completed (the plant: last sample published; a drive or the
        /// supervisor: last sample answered); u64::MAX before the first.
        pub last_step: u64,
        /// Steps completed by this incarnation.
        pub steps_done: u64,
        /// Real-time mode: periods whose sample (any source) missed the deadline.
        #[column(nondeterministic)]
        pub deadline_misses: u64,
        /// Samples declared lost, by source: drives FL FR RL RR (plant), the
        /// supervisor's reference (plant and drives).
        #[column(nondeterministic)]
        pub lost_drive_samples: [u64; 4],
        #[column(nondeterministic)]
        pub lost_reference_samples: u64,
        /// Samples that arrived after they were declared lost or missed, and
        /// samples of an older incarnation; ignored.
        #[column(nondeterministic)]
        pub stale_samples: u64,
        /// Times a wait ran past a deadline but the re-check found every sample
        /// in (a stall of the whole VM, not a lost process).
        #[column(nondeterministic)]
        pub stall_rechecks: u64,
        /// Longest wall-clock wait for the samples of one step [ns].
        #[column(nondeterministic)]
        pub max_wait_ns: u64,
        /// A drive or the supervisor: plant samples it found after a wait that
        /// ended by its timeout, not by the plant's wake-up notification (the
        /// notification was lost, or still on its way). In real time a follower
        /// never sleeps past one period, since events can be lost
        /// (docs/realtime.md); this counts how often that was needed.
        #[column(nondeterministic)]
        pub unnotified_samples: u64,
        /// Real-time mode: periods the plant itself overran by a whole period
        /// (the schedule was re-anchored).
        #[column(nondeterministic)]
        pub overruns: u64,
        /// Lock-step plant: times the logger fell more than the back-pressure
        /// window behind for a whole deadline (its streams get gaps).
        #[column(nondeterministic)]
        pub logger_waits_timed_out: u64,
        /// Plant: the incarnation of each drive (FL FR RL RR) it last declared
        /// lost, by deadline, watchdog or the orchestrator's report; 0 if none.
        /// The orchestrator resets a process whose live incarnation is here.
        #[column(nondeterministic)]
        pub lost_drive_incarnation: [u32; 4],
        /// Plant: the supervisor's incarnation it last declared lost; 0 if none.
        #[column(nondeterministic)]
        pub lost_supervisor_incarnation: u32,
        /// Lock-step plant: the logger's incarnation it last waited a whole
        /// deadline for in vain (see `logger_waits_timed_out`); 0 if none.
        #[column(nondeterministic)]
        pub logger_stalled_incarnation: u32,
    }
}

enum_u32! {
    /// What the orchestrator asks of the processes ([`ControlSample::command`]).
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Command {
        /// Begin stepping (sent once every process reported ready).
        Start = 1,
        /// Stop now, report Finished and exit 0.
        Stop = 2,
        /// The process `ControlSample::source` of incarnation
        /// `ControlSample::source_incarnation` has died (the orchestrator saw it
        /// exit): its samples will not come, so the plant takes its corner (or
        /// the references) as lost at once instead of at the deadline.
        SourceLost = 3,
    }
}

sample! {
    /// A command from the orchestrator to every process of the run.
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    #[type_name("savgs::ControlSample")]
    #[layout(size = 56, align = 8)]
    pub struct ControlSample {
        #[column(flatten)]
        pub header: Header,
        /// [`Command`] as u32.
        pub command: u32,
        /// [`Command::SourceLost`]: the [`SenderId`] (as u32) of the dead process; 0 otherwise.
        pub source: u32,
        /// [`Command::SourceLost`]: the incarnation that died; 0 otherwise.
        pub source_incarnation: u32,
        #[column(padding)]
        pub _pad: u32,
    }
}

sample! {
    /// The handshake, on the run's hello service: every process publishes one
    /// before it opens any other service of the run, and the orchestrator
    /// publishes its own first. Its layout never changes, whatever
    /// [`PROTOCOL_VERSION`] says, and it has no [`Header`]: two sides of
    /// different versions can always read each other's and say which values
    /// differ (an external process is refused on a mismatch).
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    #[type_name("savgs::Hello")]
    #[layout(size = 40, align = 4)]
    pub struct HelloSample {
        /// [`PROTOCOL_VERSION`] of the sender.
        pub protocol_version: u32,
        /// [`SenderId`] as u32.
        pub sender: u32,
        /// The sender's incarnation (1 for a process the orchestrator did not start).
        pub incarnation: u32,
        /// The sender's process id: the orchestrator watches a process it did
        /// not start through it.
        pub pid: u32,
        /// Size of the sender's [`Header`], in bytes.
        pub header_size: u32,
        /// Size of the sender's [`PlantSample`], in bytes.
        pub plant_sample_size: u32,
        /// Size of the sender's [`DriveSample`], in bytes.
        pub drive_sample_size: u32,
        /// Size of the sender's [`ReferenceSample`], in bytes.
        pub reference_sample_size: u32,
        /// Size of the sender's [`StatusSample`], in bytes.
        pub status_sample_size: u32,
        /// Size of the sender's [`ControlSample`], in bytes.
        pub control_sample_size: u32,
    }
}

impl HelloSample {
    /// This build's hello for `sender` of `incarnation`, with this process's id.
    pub fn new(sender: SenderId, incarnation: u32) -> HelloSample {
        use core::mem::size_of;
        HelloSample {
            protocol_version: PROTOCOL_VERSION,
            sender: sender as u32,
            incarnation,
            pid: std::process::id(),
            header_size: size_of::<Header>() as u32,
            plant_sample_size: size_of::<PlantSample>() as u32,
            drive_sample_size: size_of::<DriveSample>() as u32,
            reference_sample_size: size_of::<ReferenceSample>() as u32,
            status_sample_size: size_of::<StatusSample>() as u32,
            control_sample_size: size_of::<ControlSample>() as u32,
        }
    }

    /// The values in which `self` differs from `ours`, each naming both:
    /// `protocol version 7 (this savgs: 6)`, `ReferenceSample 144 bytes (this
    /// savgs: 136)`. Empty when the two sides speak the same protocol.
    pub fn mismatches(&self, ours: &HelloSample) -> Vec<String> {
        let mut v = Vec::new();
        if self.protocol_version != ours.protocol_version {
            v.push(format!("protocol version {} (this savgs: {})", self.protocol_version, ours.protocol_version));
        }
        let sizes = [
            ("Header", self.header_size, ours.header_size),
            ("PlantSample", self.plant_sample_size, ours.plant_sample_size),
            ("DriveSample", self.drive_sample_size, ours.drive_sample_size),
            ("ReferenceSample", self.reference_sample_size, ours.reference_sample_size),
            ("StatusSample", self.status_sample_size, ours.status_sample_size),
            ("ControlSample", self.control_sample_size, ours.control_sample_size),
        ];
        for (name, theirs, mine) in sizes {
            if theirs != mine {
                v.push(format!("{name} {theirs} bytes (this savgs: {mine} bytes)"));
            }
        }
        v
    }
}

/// Event ids on the wake and inbox event services.
pub mod event_id {
    constants! {
        /// Event ids notified on the wake and inbox event services.
        pub group ALL at "savgs_ipc_types::event_id" prefix "EVENT_ID_" {
            /// A new plant, drive or reference sample.
            pub const SAMPLE: usize = 1;
            /// A new control sample (Start, Stop).
            pub const CONTROL: usize = 2;
            /// A new status sample.
            pub const STATUS: usize = 3;
        }
    }
}

/// The iceoryx2 service and node names of a run, as patterns in which
/// `{run_id}` stands for the run id and `{corner}` for a corner's short name
/// ([`CORNER_NAMES`]).
pub mod service {
    /// Declares a pattern constant per service and [`ALL`].
    macro_rules! services {
        ($($(#[doc = $doc:literal])* $name:ident = $pattern:literal, $kind:expr;)*) => {
            $($(#[doc = $doc])* pub const $name: &str = $pattern;)*

            /// Every name of a run, in the order of the generated files.
            pub const ALL: &[Service] = &[$(Service { key: stringify!($name), pattern: $name, kind: $kind, doc: concat!($($doc),*) }),*];
        };
    }

    use crate::{ControlSample, Described, DriveSample, HelloSample, Layout, PlantSample, ReferenceSample, StatusSample};

    /// What a service carries.
    #[derive(Debug, Clone, Copy)]
    pub enum Kind {
        /// Publish-subscribe of the payload.
        PubSub(&'static Layout),
        /// Publish-subscribe of the payload, and an event service of the same name.
        PubSubAndEvent(&'static Layout),
        /// Event only ([`crate::event_id`]).
        Event,
        /// Not a service: the name of a process's node.
        Node,
    }

    /// One service of a run.
    #[derive(Debug, Clone, Copy)]
    pub struct Service {
        /// The name of the Rust constant, and of the C and Python ones after
        /// their prefix (`PLANT_STATE`).
        pub key: &'static str,
        pub pattern: &'static str,
        pub kind: Kind,
        pub doc: &'static str,
    }

    services! {
        /// The plant's samples.
        PLANT_STATE = "savgs/{run_id}/plant/state", Kind::PubSub(&PlantSample::LAYOUT);
        /// Each drive's samples.
        DRIVE_STATE = "savgs/{run_id}/drive/{corner}/state", Kind::PubSub(&DriveSample::LAYOUT);
        /// The supervisor's references.
        REFERENCE = "savgs/{run_id}/supervisor/reference", Kind::PubSub(&ReferenceSample::LAYOUT);
        /// Every process's status, to the orchestrator; the event of the same name signals a new one.
        STATUS = "savgs/{run_id}/status", Kind::PubSubAndEvent(&StatusSample::LAYOUT);
        /// The orchestrator's commands to every process.
        CONTROL = "savgs/{run_id}/control", Kind::PubSub(&ControlSample::LAYOUT);
        /// The plant (and the orchestrator, after a control sample) wakes the drives and the supervisor (the logger polls).
        WAKE = "savgs/{run_id}/plant/wake", Kind::Event;
        /// The drives, the supervisor (and the orchestrator) wake the plant.
        INBOX = "savgs/{run_id}/plant/inbox", Kind::Event;
        /// The handshake: every process's hello, and the orchestrator's.
        HELLO = "savgs/{run_id}/hello", Kind::PubSub(&HelloSample::LAYOUT);
        /// The node name of a process of the run.
        NODE = "savgs/{run_id}/{who}", Kind::Node;
    }

    /// `pattern` with `{run_id}` filled in, and `{corner}` or `{who}` with
    /// `part` (ignored by the patterns that have neither).
    pub fn fill(pattern: &str, run_id: &str, part: &str) -> String {
        pattern.replace("{run_id}", run_id).replace("{corner}", part).replace("{who}", part)
    }
}

impl Default for Header {
    fn default() -> Header {
        Header { protocol_version: PROTOCOL_VERSION, sender: 0, incarnation: 0, _pad: 0, step: 0, sim_time_s: 0.0, send_time_ns: 0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn check<T: Columns>(sample: &T) {
        let cols = T::columns();
        let mut names = BTreeSet::new();
        for c in cols {
            assert!(!c.name.is_empty());
            assert!(c.name.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_'), "{}", c.name);
            assert!(names.insert(c.name), "duplicate column {}", c.name);
        }
        let mut v = vec![Value::Bool(true)];
        sample.values(&mut v);
        assert_eq!(v.len(), cols.len());
        for (c, v) in cols.iter().zip(&v) {
            let ty = match v {
                Value::F64(_) => ColumnType::F64,
                Value::U64(_) => ColumnType::U64,
                Value::U32(_) => ColumnType::U32,
                Value::Bool(_) => ColumnType::Bool,
            };
            assert_eq!(ty, c.ty, "column {}", c.name);
        }
        let nondet: Vec<_> = cols.iter().filter(|c| !c.deterministic).map(|c| c.name).collect();
        assert!(nondet.contains(&"send_time_ns"));
        assert_eq!(cols[0].name, "protocol_version");
    }

    #[test]
    fn columns_are_unique_and_match_values() {
        check(&PlantSample::default());
        check(&DriveSample::default());
        check(&ReferenceSample::default());
        check(&StatusSample::default());
        check(&ControlSample::default());
    }

    #[test]
    fn values_follow_fields() {
        let mut p = PlantSample { link_angle_rad: [1.0, 2.0, 3.0, 4.0], link_drive: [0, 1, 2, 1], ..PlantSample::default() };
        p.chassis.pitch_rad = 5.0;
        p.energy.kinetic_j = 6.0;
        let mut v = Vec::new();
        p.values(&mut v);
        let at = |name: &str| PlantSample::columns().iter().position(|c| c.name == name).unwrap();
        assert_eq!(v[at("link_angle_rl_rad")], Value::F64(3.0));
        assert_eq!(v[at("link_drive_rr")], Value::U32(1));
        assert_eq!(v[at("pitch_rad")], Value::F64(5.0));
        assert_eq!(v[at("energy_kinetic_j")], Value::F64(6.0));
        let mut d = DriveSample { limit_flags: limit::VOLTAGE, ..DriveSample::default() };
        d.period.link_torque_nm = 7.0;
        d.period.energy.magnetic_j = 8.0;
        d.values(&mut v);
        let at = |name: &str| DriveSample::columns().iter().position(|c| c.name == name).unwrap();
        assert_eq!(v[at("limit_voltage")], Value::Bool(true));
        assert_eq!(v[at("limit_current")], Value::Bool(false));
        assert_eq!(v[at("link_torque_nm")], Value::F64(7.0));
        assert_eq!(v[at("energy_magnetic_j")], Value::F64(8.0));
    }

    /// A field's doc bracket (`[m/s]`) and its name's unit suffix agree:
    /// a doc giving a unit the name lacks, or another one, fails.
    #[test]
    fn units_in_names_match_the_docs() {
        let mut bad = Vec::new();
        for l in generate::layouts() {
            for f in l.fields {
                let Some(bracket) = declare::doc_bracket(f.doc) else { continue };
                let from_name = declare::unit_suffix(f.name).map(|i| declare::UNIT_SUFFIXES[i].1);
                let ok = match from_name {
                    Some(u) => bracket == u || bracket.starts_with(&format!("{u} ")),
                    None => bracket == "-",
                };
                if !ok {
                    bad.push(format!("{}::{}: doc says [{bracket}], name says {from_name:?}", l.name, f.name));
                }
            }
        }
        assert!(bad.is_empty(), "{bad:#?}");
    }

    /// A prefixed nested struct's columns are its own, each after the
    /// prefix, in its field order; the field records the prefix.
    #[test]
    fn prefixed_columns_follow_the_nested_struct() {
        let inner = DriveEnergy::columns();
        let outer = DrivePeriod::columns();
        let first = outer.iter().position(|c| c.name == "energy_dc_in_j").unwrap();
        for (i, c) in inner.iter().enumerate() {
            assert_eq!(outer[first + i], Column { name: format!("energy_{}", c.name).leak(), ..*c });
        }
        let field = DrivePeriod::LAYOUT.fields.iter().find(|f| f.name == "energy").unwrap();
        assert_eq!((field.prefix, field.columns.len()), ("energy_", inner.len()));
        assert!(PlantSample::LAYOUT.fields.iter().all(|f| f.prefix.is_empty() || f.name == "energy"));
    }

    #[test]
    fn corner_columns_put_the_corner_before_the_unit() {
        let name = |f: &str, c| {
            String::from_utf8(match f.len() {
                14 => declare::corner_name::<17>(f, c).to_vec(),
                18 => declare::corner_name::<21>(f, c).to_vec(),
                _ => unreachable!(),
            })
            .unwrap()
        };
        assert_eq!(name("link_torque_nm", 3), "link_torque_rr_nm");
        assert_eq!(name("installation_r", 0), "installation_r_fl");
        assert_eq!(name("installation_ratio", 1), "installation_ratio_fr");
        assert_eq!(declare::unit_suffix("link_speed_rad_s").map(|i| declare::UNIT_SUFFIXES[i].0), Some("_rad_s"));
        assert_eq!(declare::unit_suffix("lost_drive_samples"), None);
    }

    #[test]
    fn layouts_cover_every_byte_and_column() {
        for l in generate::layouts() {
            let end = l.fields.iter().fold(0, |end, f| {
                assert_eq!(f.offset, end, "{}::{}", l.name, f.name);
                end + f.size
            });
            assert_eq!(end, l.size, "{}", l.name);
            assert_eq!(l.columns.len(), l.fields.iter().map(|f| f.columns.len()).sum::<usize>(), "{}", l.name);
        }
        assert_eq!(PlantSample::columns().len(), PlantSample::LAYOUT.columns.len());
        assert_eq!(DriveSample::columns()[0].name, "protocol_version");
    }

    #[test]
    fn enums_round_trip() {
        for s in [SenderId::Plant, SenderId::DriveRL, SenderId::Orchestrator] {
            assert_eq!(SenderId::from_u32(s as u32), Some(s));
        }
        assert_eq!(SenderId::drive(2), Some(SenderId::DriveRL));
        assert_eq!(SenderId::DriveRL.corner_index(), Some(2));
        assert_eq!(ProcessState::from_u32(4), Some(ProcessState::Failed));
        assert_eq!(ErrorCode::from_u32(4), Some(ErrorCode::PlantLost));
        assert_eq!(Command::from_u32(0), None);
    }
}
