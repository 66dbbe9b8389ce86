//! Sample types exchanged by the SAVGS processes over iceoryx2.
//!
//! Every type is `#[repr(C)]`, `Copy`, fixed size, without pointers,
//! `ZeroCopySend`, with a stable `#[type_name("savgs::...")]` so that every
//! crate that links this one connects to the same services. Every sample
//! starts with a [`Header`].
//!
//! Every sample also implements [`Columns`]: a flat, named list of its
//! values, which the logger writes as Parquet columns and the tests compare
//! bit for bit.

use iceoryx2::prelude::ZeroCopySend;

/// Bumped whenever the layout or meaning of any sample changes.
pub const PROTOCOL_VERSION: u32 = 6;

/// Who sent a sample.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("savgs::Header")]
pub struct Header {
    /// [`PROTOCOL_VERSION`] of the sender.
    pub protocol_version: u32,
    /// [`SenderId`] as u32.
    pub sender: u32,
    /// Starts at 1 and grows by one each time the orchestrator restarts the
    /// sending process; a sample from an old incarnation is ignored.
    pub incarnation: u32,
    pub _pad: u32,
    /// Actuator-period index the sample belongs to.
    pub step: u64,
    /// Simulated time of `step` [s].
    pub sim_time_s: f64,
    /// Wall-clock send time [ns since the Unix epoch]. Not a simulated value:
    /// it differs between runs and is left out of bit-for-bit comparisons.
    pub send_time_ns: u64,
}

/// The actor that sent a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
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

/// Total number of values of the columns listed in `parts` (compile time).
const fn total_len(parts: &[&[Column]]) -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < parts.len() {
        n += parts[i].len();
        i += 1;
    }
    n
}

/// Concatenates `parts` into one array at compile time, so that every
/// sample's column list is a plain `static`.
const fn flatten<const N: usize>(parts: &[&[Column]]) -> [Column; N] {
    let mut out = [Column { name: "", ty: ColumnType::U32, deterministic: true }; N];
    let mut k = 0;
    let mut i = 0;
    while i < parts.len() {
        let mut j = 0;
        while j < parts[i].len() {
            out[k] = parts[i][j];
            k += 1;
            j += 1;
        }
        i += 1;
    }
    out
}

/// The columns of one entry of a [`impl_columns!`] list: one for a scalar
/// (`s`), four for a per-corner array (`c`, named `<prefix>_fl<unit>` ...).
macro_rules! col_part {
    (s [$name:literal] $ty:ident $det:literal) => {
        &[Column { name: $name, ty: ColumnType::$ty, deterministic: $det }]
    };
    (c [$pre:literal, $unit:literal] $ty:ident $det:literal) => {
        &[
            Column { name: concat!($pre, "_fl", $unit), ty: ColumnType::$ty, deterministic: $det },
            Column { name: concat!($pre, "_fr", $unit), ty: ColumnType::$ty, deterministic: $det },
            Column { name: concat!($pre, "_rl", $unit), ty: ColumnType::$ty, deterministic: $det },
            Column { name: concat!($pre, "_rr", $unit), ty: ColumnType::$ty, deterministic: $det },
        ]
    };
}

/// Pushes the values of one entry of a [`impl_columns!`] list.
macro_rules! val_part {
    ($out:ident, $self_:ident, s, $ty:ident, |$x:ident, $i:ident| $e:expr) => {{
        let $x = $self_;
        $out.push(Value::$ty($e));
    }};
    ($out:ident, $self_:ident, c, $ty:ident, |$x:ident, $i:ident| $e:expr) => {{
        let $x = $self_;
        for $i in 0..4usize {
            $out.push(Value::$ty($e));
        }
    }};
}

/// Implements [`Columns`] from one list, so that names and values can never
/// drift apart: each entry is `s ["name"]` (one value) or
/// `c ["prefix", "_unit"]` (one value per corner, FL FR RL RR), the column
/// type, whether it is deterministic, and how to read the value.
macro_rules! impl_columns {
    ($t:ty { $($kind:ident [$($lit:literal),+] $ty:ident $det:literal |$x:ident, $i:ident| $e:expr;)* }) => {
        impl Columns for $t {
            fn columns() -> &'static [Column] {
                const PARTS: &[&[Column]] = &[$(col_part!($kind [$($lit),+] $ty $det)),*];
                static COLUMNS: [Column; total_len(PARTS)] = flatten::<{ total_len(PARTS) }>(PARTS);
                &COLUMNS
            }

            #[allow(unused_variables)]
            fn values(&self, out: &mut Vec<Value>) {
                out.clear();
                $(val_part!(out, self, $kind, $ty, |$x, $i| $e);)*
            }
        }
    };
}

/// The header columns, first in every sample's list.
macro_rules! header_columns {
    ($t:ty { $($rest:tt)* }) => {
        impl_columns!($t {
            s ["protocol_version"] U32 true |x, i| x.header.protocol_version;
            s ["sender"] U32 true |x, i| x.header.sender;
            s ["incarnation"] U32 true |x, i| x.header.incarnation;
            s ["step"] U64 true |x, i| x.header.step;
            s ["sim_time_s"] F64 true |x, i| x.header.sim_time_s;
            s ["send_time_ns"] U64 false |x, i| x.header.send_time_ns;
            $($rest)*
        });
    };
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

    pub fn from_u32(v: u32) -> Option<SenderId> {
        use SenderId::*;
        [Plant, DriveFL, DriveFR, DriveRL, DriveRR, Supervisor, Logger, Orchestrator].into_iter().find(|s| *s as u32 == v)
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

/// `PlantSample::link_drive` code: the link is rigid at rotation 0.
pub const LINK_LOCKED: u32 = 0;
/// `PlantSample::link_drive` code: a live drive's torque was applied.
pub const LINK_TORQUE: u32 = 1;
/// `PlantSample::link_drive` code: no drive, unpowered gearbox friction only.
pub const LINK_UNPOWERED: u32 = 2;

/// The plant's state at the end of step `header.step` (`savgs_plant::PlantOutput`
/// field for field), plus how each link was driven during the period that
/// led to it. Per-corner arrays are indexed FL FR RL RR.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
#[type_name("savgs::PlantSample")]
pub struct PlantSample {
    pub header: Header,
    /// Forward speed of the chassis [m/s].
    pub speed_mps: f64,
    /// The manoeuvre's reference speed [m/s].
    pub speed_ref_mps: f64,
    /// Longitudinal acceleration (sensor, chassis frame) [m/s^2].
    pub ax_mps2: f64,
    /// Pitch, positive nose-up [rad].
    pub pitch_rad: f64,
    /// Pitch rate, positive nose-up [rad/s].
    pub pitch_rate_rad_s: f64,
    /// Roll, positive right side down [rad].
    pub roll_rad: f64,
    /// Heave of the CoM from static equilibrium, up [m].
    pub heave_m: f64,
    /// Ground clearance at the front/rear ends of the underbody [m].
    pub clearance_front_m: f64,
    pub clearance_rear_m: f64,
    /// Ground clearance below the front/rear axles [m].
    pub clearance_front_axle_m: f64,
    pub clearance_rear_axle_m: f64,
    /// Driver commands, 0..1.
    pub throttle: f64,
    pub brake: f64,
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
    /// Energy ledger of the plant (eq. 26) [J]; see `savgs_plant::PlantEnergy`.
    pub energy_engine_in_j: f64,
    pub energy_link_port_in_j: f64,
    pub energy_aero_out_j: f64,
    pub energy_tire_slip_out_j: f64,
    pub energy_strut_damper_out_j: f64,
    pub energy_tire_radial_damping_out_j: f64,
    pub energy_differential_out_j: f64,
    pub energy_brakes_out_j: f64,
    pub energy_unpowered_link_friction_out_j: f64,
    pub energy_tire_rolling_out_j: f64,
    pub energy_link_lock_out_j: f64,
    pub energy_kinetic_j: f64,
    pub energy_gravitational_j: f64,
    pub energy_spring_j: f64,
    pub energy_error_j: f64,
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
    pub reference_valid: u32,
    pub _pad: u32,
    /// The torque applied over that period [N m] (0 unless `LINK_TORQUE`).
    pub link_torque_nm: [f64; 4],
    /// Real-time mode: how late the plant woke for this step's period, the
    /// overshoot of clock_nanosleep(TIMER_ABSTIME) past t0 + k * period, or
    /// the overrun if the previous step ran past it (what cyclictest
    /// measures for a bare thread) [ns]. 0 in lock-step.
    pub wake_late_ns: u64,
}

header_columns!(PlantSample {
    s ["speed_mps"] F64 true |x, i| x.speed_mps;
    s ["speed_ref_mps"] F64 true |x, i| x.speed_ref_mps;
    s ["ax_mps2"] F64 true |x, i| x.ax_mps2;
    s ["pitch_rad"] F64 true |x, i| x.pitch_rad;
    s ["pitch_rate_rad_s"] F64 true |x, i| x.pitch_rate_rad_s;
    s ["roll_rad"] F64 true |x, i| x.roll_rad;
    s ["heave_m"] F64 true |x, i| x.heave_m;
    s ["clearance_front_m"] F64 true |x, i| x.clearance_front_m;
    s ["clearance_rear_m"] F64 true |x, i| x.clearance_rear_m;
    s ["clearance_front_axle_m"] F64 true |x, i| x.clearance_front_axle_m;
    s ["clearance_rear_axle_m"] F64 true |x, i| x.clearance_rear_axle_m;
    s ["throttle"] F64 true |x, i| x.throttle;
    s ["brake"] F64 true |x, i| x.brake;
    c ["link_angle", "_rad"] F64 true |x, i| x.link_angle_rad[i];
    c ["link_speed", "_rad_s"] F64 true |x, i| x.link_speed_rad_s[i];
    c ["link_accel", "_rad_s2"] F64 true |x, i| x.link_accel_rad_s2[i];
    c ["strut_force", "_n"] F64 true |x, i| x.strut_force_n[i];
    c ["strut_length", "_m"] F64 true |x, i| x.strut_length_m[i];
    c ["tire_load", "_n"] F64 true |x, i| x.tire_load_n[i];
    c ["wishbone_angle", "_rad"] F64 true |x, i| x.wishbone_angle_rad[i];
    c ["wheel_speed", "_rad_s"] F64 true |x, i| x.wheel_speed_rad_s[i];
    c ["tire_fx", "_n"] F64 true |x, i| x.tire_fx_n[i];
    c ["installation_ratio", ""] F64 true |x, i| x.installation_ratio[i];
    c ["link_port_work", "_j"] F64 true |x, i| x.link_port_work_j[i];
    s ["energy_engine_in_j"] F64 true |x, i| x.energy_engine_in_j;
    s ["energy_link_port_in_j"] F64 true |x, i| x.energy_link_port_in_j;
    s ["energy_aero_out_j"] F64 true |x, i| x.energy_aero_out_j;
    s ["energy_tire_slip_out_j"] F64 true |x, i| x.energy_tire_slip_out_j;
    s ["energy_strut_damper_out_j"] F64 true |x, i| x.energy_strut_damper_out_j;
    s ["energy_tire_radial_damping_out_j"] F64 true |x, i| x.energy_tire_radial_damping_out_j;
    s ["energy_differential_out_j"] F64 true |x, i| x.energy_differential_out_j;
    s ["energy_brakes_out_j"] F64 true |x, i| x.energy_brakes_out_j;
    s ["energy_unpowered_link_friction_out_j"] F64 true |x, i| x.energy_unpowered_link_friction_out_j;
    s ["energy_tire_rolling_out_j"] F64 true |x, i| x.energy_tire_rolling_out_j;
    s ["energy_link_lock_out_j"] F64 true |x, i| x.energy_link_lock_out_j;
    s ["energy_kinetic_j"] F64 true |x, i| x.energy_kinetic_j;
    s ["energy_gravitational_j"] F64 true |x, i| x.energy_gravitational_j;
    s ["energy_spring_j"] F64 true |x, i| x.energy_spring_j;
    s ["energy_error_j"] F64 true |x, i| x.energy_error_j;
    c ["link_drive", ""] U32 true |x, i| x.link_drive[i];
    c ["drive_incarnation", ""] U32 true |x, i| x.drive_incarnation[i];
    s ["reference_valid"] Bool true |x, i| x.reference_valid != 0;
    c ["link_torque", "_nm"] F64 true |x, i| x.link_torque_nm[i];
    s ["wake_late_ns"] U64 false |x, i| x.wake_late_ns;
});

/// `DriveSample::limit_flags` bits, the same as `savgs_drive::LimitFlags`
/// (a test of savgs-shell checks they agree).
pub mod limit {
    /// Sat B1: current magnitude limit (22a).
    pub const CURRENT: u32 = 1 << 0;
    /// Sat B2: gearbox torque limit (22b).
    pub const TORQUE: u32 = 1 << 1;
    /// Speed-limit feedback (23) non-zero.
    pub const SPEED: u32 = 1 << 2;
    /// Modulation circle m <= 1 (24).
    pub const VOLTAGE: u32 = 1 << 3;
    /// V_max reduced by the power limit (25).
    pub const POWER: u32 = 1 << 4;
    /// Anti-windup of loop B held its integrator.
    pub const B_WINDUP: u32 = 1 << 5;
}

/// One drive's output for the period starting at plant step `header.step`
/// (`savgs_drive::DriveOutput` field for field), and the reference it got.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
#[type_name("savgs::DriveSample")]
pub struct DriveSample {
    pub header: Header,
    /// Corner index, FL FR RL RR = 0..4.
    pub corner: u32,
    /// Limits active at any substep of the period, bits of [`limit`].
    pub limit_flags: u32,
    /// 1 if the drive received a reference for this period, 0 if the
    /// supervisor was lost (the drive ramps to 0).
    pub reference_valid: u32,
    pub _pad: u32,
    /// The reference received [rad] (0 when not valid).
    pub reference_in_rad: f64,
    /// Link torque for the period [N m].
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
    /// Modulation index [-].
    pub modulation: f64,
    /// Mean DC power over the period, positive drawn [W].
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
    /// The drive's energy ledger since start [J]; see `savgs_drive::DriveEnergy`.
    pub energy_dc_in_j: f64,
    pub energy_link_work_out_j: f64,
    pub energy_bridge_loss_j: f64,
    pub energy_copper_loss_j: f64,
    pub energy_core_loss_j: f64,
    pub energy_stray_loss_j: f64,
    pub energy_mechanical_loss_j: f64,
    pub energy_gearbox_loss_j: f64,
    pub energy_magnetic_j: f64,
    pub energy_error_j: f64,
    /// Largest modulation index of any substep of the period [-].
    pub modulation_max: f64,
    /// Mean drive-side link power over the period [W].
    pub link_power_w: f64,
    /// q-axis current reference after Sat B1, B2 and g [A].
    pub i_qm_ref_a: f64,
    /// Current limit I_max in effect for the period [A].
    pub current_limit_a: f64,
    /// Link torque limit in effect for the period [N m].
    pub link_torque_limit_nm: f64,
}

header_columns!(DriveSample {
    s ["corner"] U32 true |x, i| x.corner;
    s ["limit_flags"] U32 true |x, i| x.limit_flags;
    s ["limit_current"] Bool true |x, i| x.limit_flags & limit::CURRENT != 0;
    s ["limit_torque"] Bool true |x, i| x.limit_flags & limit::TORQUE != 0;
    s ["limit_speed"] Bool true |x, i| x.limit_flags & limit::SPEED != 0;
    s ["limit_voltage"] Bool true |x, i| x.limit_flags & limit::VOLTAGE != 0;
    s ["limit_power"] Bool true |x, i| x.limit_flags & limit::POWER != 0;
    s ["limit_b_windup"] Bool true |x, i| x.limit_flags & limit::B_WINDUP != 0;
    s ["reference_valid"] Bool true |x, i| x.reference_valid != 0;
    s ["reference_in_rad"] F64 true |x, i| x.reference_in_rad;
    s ["link_torque_nm"] F64 true |x, i| x.link_torque_nm;
    s ["reference_used_rad"] F64 true |x, i| x.reference_used_rad;
    s ["i_d_a"] F64 true |x, i| x.i_d_a;
    s ["i_q_a"] F64 true |x, i| x.i_q_a;
    s ["i_dm_a"] F64 true |x, i| x.i_dm_a;
    s ["i_qm_a"] F64 true |x, i| x.i_qm_a;
    s ["v_d_v"] F64 true |x, i| x.v_d_v;
    s ["v_q_v"] F64 true |x, i| x.v_q_v;
    s ["modulation"] F64 true |x, i| x.modulation;
    s ["dc_power_w"] F64 true |x, i| x.dc_power_w;
    s ["bridge_loss_w"] F64 true |x, i| x.bridge_loss_w;
    s ["copper_loss_w"] F64 true |x, i| x.copper_loss_w;
    s ["core_loss_w"] F64 true |x, i| x.core_loss_w;
    s ["stray_loss_w"] F64 true |x, i| x.stray_loss_w;
    s ["mechanical_loss_w"] F64 true |x, i| x.mechanical_loss_w;
    s ["gearbox_loss_w"] F64 true |x, i| x.gearbox_loss_w;
    s ["rotor_speed_rad_s"] F64 true |x, i| x.rotor_speed_rad_s;
    s ["energy_dc_in_j"] F64 true |x, i| x.energy_dc_in_j;
    s ["energy_link_work_out_j"] F64 true |x, i| x.energy_link_work_out_j;
    s ["energy_bridge_loss_j"] F64 true |x, i| x.energy_bridge_loss_j;
    s ["energy_copper_loss_j"] F64 true |x, i| x.energy_copper_loss_j;
    s ["energy_core_loss_j"] F64 true |x, i| x.energy_core_loss_j;
    s ["energy_stray_loss_j"] F64 true |x, i| x.energy_stray_loss_j;
    s ["energy_mechanical_loss_j"] F64 true |x, i| x.energy_mechanical_loss_j;
    s ["energy_gearbox_loss_j"] F64 true |x, i| x.energy_gearbox_loss_j;
    s ["energy_magnetic_j"] F64 true |x, i| x.energy_magnetic_j;
    s ["energy_error_j"] F64 true |x, i| x.energy_error_j;
    s ["modulation_max"] F64 true |x, i| x.modulation_max;
    s ["link_power_w"] F64 true |x, i| x.link_power_w;
    s ["i_qm_ref_a"] F64 true |x, i| x.i_qm_ref_a;
    s ["current_limit_a"] F64 true |x, i| x.current_limit_a;
    s ["link_torque_limit_nm"] F64 true |x, i| x.link_torque_limit_nm;
});

/// The supervisor's references computed from plant sample `header.step`
/// (`savgs_supervisor::SupervisorOutput`), per corner FL FR RL RR.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
#[type_name("savgs::ReferenceSample")]
pub struct ReferenceSample {
    pub header: Header,
    /// Link reference theta* after Sat A [rad].
    pub reference_rad: [f64; 4],
    /// The blend term f(a_x, th_off, th) [rad].
    pub blend_rad: [f64; 4],
    /// Block A's pitch correction [rad].
    pub delta_rad: [f64; 4],
}

header_columns!(ReferenceSample {
    c ["reference", "_rad"] F64 true |x, i| x.reference_rad[i];
    c ["blend", "_rad"] F64 true |x, i| x.blend_rad[i];
    c ["delta", "_rad"] F64 true |x, i| x.delta_rad[i];
});

/// Life cycle of a process, as reported in [`StatusSample::state`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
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

impl ProcessState {
    pub fn from_u32(v: u32) -> Option<ProcessState> {
        use ProcessState::*;
        [Ready, Running, Finished, Failed].into_iter().find(|s| *s as u32 == v)
    }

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

/// Why a process failed, as reported in [`StatusSample::error_code`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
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

impl ErrorCode {
    pub fn from_u32(v: u32) -> Option<ErrorCode> {
        use ErrorCode::*;
        [None, Config, Ipc, Model, PlantLost, ParentDied, Protocol].into_iter().find(|s| *s as u32 == v)
    }
}

/// A process's health, published on the run's status service on every state
/// change and every `status_period` steps.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
#[type_name("savgs::StatusSample")]
pub struct StatusSample {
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
    pub deadline_misses: u64,
    /// Samples declared lost, by source: drives FL FR RL RR (plant), the
    /// supervisor's reference (plant and drives).
    pub lost_drive_samples: [u64; 4],
    pub lost_reference_samples: u64,
    /// Samples that arrived after they were declared lost or missed, and
    /// samples of an older incarnation; ignored.
    pub stale_samples: u64,
    /// Times a wait ran past a deadline but the re-check found every sample
    /// in (a stall of the whole VM, not a lost process).
    pub stall_rechecks: u64,
    /// Longest wall-clock wait for the samples of one step [ns].
    pub max_wait_ns: u64,
    /// A drive or the supervisor: plant samples it found after a wait that
    /// ended by its timeout, not by the plant's wake-up notification (the
    /// notification was lost, or still on its way). In real time a follower
    /// never sleeps past one period, since events can be lost
    /// (docs/realtime.md); this counts how often that was needed.
    pub unnotified_samples: u64,
    /// Real-time mode: periods the plant itself overran by a whole period
    /// (the schedule was re-anchored).
    pub overruns: u64,
    /// Lock-step plant: times the logger fell more than the back-pressure
    /// window behind for a whole deadline (its streams get gaps).
    pub logger_waits_timed_out: u64,
    /// Plant: the incarnation of each drive (FL FR RL RR) it last declared
    /// lost, by deadline, watchdog or the orchestrator's report; 0 if none.
    /// The orchestrator resets a process whose live incarnation is here.
    pub lost_drive_incarnation: [u32; 4],
    /// Plant: the supervisor's incarnation it last declared lost; 0 if none.
    pub lost_supervisor_incarnation: u32,
    /// Lock-step plant: the logger's incarnation it last waited a whole
    /// deadline for in vain (see `logger_waits_timed_out`); 0 if none.
    pub logger_stalled_incarnation: u32,
}

header_columns!(StatusSample {
    s ["state"] U32 true |x, i| x.state;
    s ["error_code"] U32 true |x, i| x.error_code;
    s ["last_step"] U64 true |x, i| x.last_step;
    s ["steps_done"] U64 true |x, i| x.steps_done;
    s ["deadline_misses"] U64 false |x, i| x.deadline_misses;
    c ["lost_drive_samples", ""] U64 false |x, i| x.lost_drive_samples[i];
    s ["lost_reference_samples"] U64 false |x, i| x.lost_reference_samples;
    s ["stale_samples"] U64 false |x, i| x.stale_samples;
    s ["stall_rechecks"] U64 false |x, i| x.stall_rechecks;
    s ["max_wait_ns"] U64 false |x, i| x.max_wait_ns;
    s ["unnotified_samples"] U64 false |x, i| x.unnotified_samples;
    s ["overruns"] U64 false |x, i| x.overruns;
    s ["logger_waits_timed_out"] U64 false |x, i| x.logger_waits_timed_out;
    c ["lost_drive_incarnation", ""] U32 false |x, i| x.lost_drive_incarnation[i];
    s ["lost_supervisor_incarnation"] U32 false |x, i| x.lost_supervisor_incarnation;
    s ["logger_stalled_incarnation"] U32 false |x, i| x.logger_stalled_incarnation;
});

/// What the orchestrator asks of the processes ([`ControlSample::command`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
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

impl Command {
    pub fn from_u32(v: u32) -> Option<Command> {
        [Command::Start, Command::Stop, Command::SourceLost].into_iter().find(|c| *c as u32 == v)
    }
}

/// A command from the orchestrator to every process of the run.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
#[type_name("savgs::ControlSample")]
pub struct ControlSample {
    pub header: Header,
    /// [`Command`] as u32.
    pub command: u32,
    /// [`Command::SourceLost`]: the [`SenderId`] (as u32) of the dead process; 0 otherwise.
    pub source: u32,
    /// [`Command::SourceLost`]: the incarnation that died; 0 otherwise.
    pub source_incarnation: u32,
    pub _pad: u32,
}

header_columns!(ControlSample {
    s ["command"] U32 true |x, i| x.command;
    s ["source"] U32 true |x, i| x.source;
    s ["source_incarnation"] U32 true |x, i| x.source_incarnation;
});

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
        let p = PlantSample { link_angle_rad: [1.0, 2.0, 3.0, 4.0], link_drive: [0, 1, 2, 1], ..PlantSample::default() };
        let mut v = Vec::new();
        p.values(&mut v);
        let at = |name: &str| PlantSample::columns().iter().position(|c| c.name == name).unwrap();
        assert_eq!(v[at("link_angle_rl_rad")], Value::F64(3.0));
        assert_eq!(v[at("link_drive_rr")], Value::U32(1));
        let d = DriveSample { limit_flags: limit::VOLTAGE, ..DriveSample::default() };
        d.values(&mut v);
        let at = |name: &str| DriveSample::columns().iter().position(|c| c.name == name).unwrap();
        assert_eq!(v[at("limit_voltage")], Value::Bool(true));
        assert_eq!(v[at("limit_current")], Value::Bool(false));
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
