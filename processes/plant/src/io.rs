//! The plant's port: what it takes each actuator period and what it gives.
//! Arrays of four are indexed by `savgs_config::Corner as usize`.

/// How one corner's link is driven during the next actuator period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinkDrive {
    /// The link is rigid at link rotation 0: the original passive car with a
    /// conventional strut mount.
    Locked,
    /// A live drive applies this torque to the link about G [N m], held over
    /// the period (positive increases the link rotation theta).
    Torque(f64),
    /// The drive is dead or switched off: no actuator torque, only the
    /// passive braking of the unpowered actuator, its safe state (back-emf
    /// into the phases' circuit, friction, windage; `safe_state`). The strut
    /// force drives the link back to link rotation 0 (fail-safe reversion).
    Unpowered,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantInput {
    pub links: [LinkDrive; 4],
}

/// Per-corner sensors and states at the end of a step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CornerOutput {
    /// Link rotation theta = th_SL - th_SL_se [rad] (0 = passive position).
    pub link_angle_rad: f64,
    /// d theta / dt [rad/s].
    pub link_speed_rad_s: f64,
    /// d^2 theta / dt^2 at the sample instant [rad/s^2], for the drive's
    /// extrapolation of the link speed over the next period.
    pub link_accel_rad_s2: f64,
    /// Spring-damper force along the strut, positive in compression [N].
    pub strut_force_n: f64,
    /// Strut length l_SD = |EF| [m] (eq. 8).
    pub strut_length_m: f64,
    /// Vertical tire load, positive pressing on the road [N].
    pub tire_load_n: f64,
    /// Lower wishbone angle th_LW [rad] (eq. 9).
    pub wishbone_angle_rad: f64,
    /// Wheel spin speed [rad/s].
    pub wheel_speed_rad_s: f64,
    /// Longitudinal tire force on the car, positive forward [N].
    pub tire_fx_n: f64,
    /// Installation ratio at the current state, as a positive number:
    /// -dl_SD/dz_I, strut compression per unit of wheel bump [-] (0.56 at
    /// static equilibrium, Table I).
    pub installation_ratio: f64,
    /// Work done by the actuator torque on this link since t = 0 [J]
    /// (the link port, counted once: sum of T * d theta).
    pub link_port_work_j: f64,
}

pub use savgs_ipc_types::{ChassisState, PlantEnergy};

/// Everything the other actors and the reports need, at time `t_s`.
/// The chassis state and the energy ledger are the plant sample's own
/// structs (declared once, in savgs-ipc-types); the corners become its
/// per-corner arrays.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantOutput {
    pub step: u64,
    pub t_s: f64,
    pub chassis: ChassisState,
    pub corners: [CornerOutput; 4],
    pub energy: PlantEnergy,
}
