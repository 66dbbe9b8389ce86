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

/// The drive's energy ledger since start [J]:
/// dc_in = link_work_out + bridge + copper + core + stray + mechanical +
/// gearbox + (magnetic - magnetic at start).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveEnergy {
    pub dc_in_j: f64,
    pub link_work_out_j: f64,
    pub bridge_loss_j: f64,
    pub copper_loss_j: f64,
    pub core_loss_j: f64,
    pub stray_loss_j: f64,
    pub mechanical_loss_j: f64,
    pub gearbox_loss_j: f64,
    /// Magnetic energy in the inductances now.
    pub magnetic_j: f64,
    /// dc_in - everything else: the drive's own balance error.
    pub error_j: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveOutput {
    /// Link torque T_lss for the period [N m], held by the plant over it.
    pub link_torque_nm: f64,
    /// The reference actually tracked (after ramps and Sat A) [rad].
    pub reference_used_rad: f64,
    /// End-of-period electrical state.
    pub i_d_a: f64,
    pub i_q_a: f64,
    pub i_dm_a: f64,
    pub i_qm_a: f64,
    pub v_d_v: f64,
    pub v_q_v: f64,
    /// Modulation index m = sqrt(m_d^2 + m_q^2) (24).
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
    pub limits: LimitFlags,
    pub energy: DriveEnergy,
    /// Largest modulation index of any substep of the period (24) [-].
    pub modulation_max: f64,
    /// Mean drive-side link power T_lss * w_link (w_link extrapolated) [W].
    pub link_power_w: f64,
    /// The q-axis current reference i_qm* after Sat B1, B2 and g (23) [A].
    pub i_qm_ref_a: f64,
    /// I_max of (22a) in effect for the period (blended) [A].
    pub current_limit_a: f64,
    /// T_lss_max of (22b) in effect for the period (blended) [N m].
    pub link_torque_limit_nm: f64,
}
