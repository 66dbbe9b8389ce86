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

pub use savgs_ipc_types::limit;

/// Which limits were active at any substep of the period: a set of the
/// [`limit`] bits (Sat B1 (22a), Sat B2 (22b), the speed feedback (23), the
/// modulation circle (24), the power limit (25), B's anti-windup), which the
/// drive's sample carries as its `limit_flags`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LimitFlags(pub u32);

impl LimitFlags {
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
    /// Limits active at any substep of the period.
    pub limits: LimitFlags,
    /// The period's link torque, states, losses and energy ledger.
    pub period: DrivePeriod,
}
