//! The drive's port, once per actuator period.

use savgs_config::maneuver::ActuatorEnvelope;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveInput {
    /// Measured link rotation theta at the start of the period [rad].
    pub link_angle_rad: f64,
    /// Measured link speed [rad/s].
    pub link_speed_rad_s: f64,
    /// Link acceleration reported by the plant [rad/s^2]: the drive
    /// extrapolates the link speed linearly over the period with it.
    pub link_accel_rad_s2: f64,
    /// Reference theta* from the supervisor [rad], or `None` when the
    /// supervisor is lost: the drive then ramps its reference to 0.
    pub reference_rad: Option<f64>,
    /// Longitudinal acceleration of the car [m/s^2] (for the limit blend).
    pub ax_mps2: f64,
    pub envelope: ActuatorEnvelope,
}

/// Which limits were active at any substep of the period (bit set).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LimitFlags(pub u32);

impl LimitFlags {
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
    /// Anti-windup of B held its integrator.
    pub const B_WINDUP: u32 = 1 << 5;

    pub fn has(self, flag: u32) -> bool {
        self.0 & flag != 0
    }
}

pub use savgs_ipc_types::{DriveEnergy, DrivePeriod};

/// What the drive gives for one actuator period: the limits it hit and the
/// rest as the drive's sample carries it ([`DrivePeriod`], declared once in
/// savgs-ipc-types, with the link torque for the plant and the energy ledger).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveOutput {
    pub limits: LimitFlags,
    pub period: DrivePeriod,
}
