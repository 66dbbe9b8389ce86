//! Supervisor parameters: block A, the blend f of eq. (21a) and Sat A
//! (paper Fig. 10, Table III). File: `control.toml`.

use crate::{units, ConfigError, Ctx, Validate};
use serde::Deserialize;

/// PID gains `[Kp, Ki, Kd]` of block A for one axle: link angle [rad] per
/// pitch error [rad] (Kp), per pitch-error integral [rad s] (Ki), per
/// pitch-error rate [rad/s] (Kd).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitchGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Supervisor {
    /// Block A, front axle (Table III: [70, 0, 14]).
    pub front: PitchGains,
    /// Block A, rear axle (Table III: [400, 0, 80]).
    pub rear: PitchGains,
    /// Pitch reference Psi* [rad]; 0 in all of the paper's results.
    #[serde(rename = "pitch_reference_deg", deserialize_with = "units::deg")]
    pub pitch_reference_rad: f64,
    /// Offset angle theta_off of eq. (21a) [rad], used by the `savgs-offset` case.
    #[serde(rename = "theta_offset_deg", deserialize_with = "units::deg")]
    pub theta_offset_rad: f64,
    /// Upper bound of Sat A [rad] (the paper: <= 180 deg).
    #[serde(rename = "theta_max_deg", deserialize_with = "units::deg")]
    pub theta_max_rad: f64,
    /// a_x,th1 of eq. (21a) [s^2/m]: steepness of the blend.
    pub ax_th1_s2_per_m: f64,
    /// a_x,th2 of eq. (21a) [m/s^2]: acceleration at the middle of the blend.
    pub ax_th2_mps2: f64,
    /// Whether the blend of eq. (21a) uses |a_x| (so braking behaves like
    /// accelerating) instead of the signed a_x the paper writes.
    pub blend_uses_abs_ax: bool,
    /// Time constant of a first-order low-pass on the measured a_x before
    /// the blend of eq. (21a) [s] (file: `ax_filter_ms`); 0 reads a_x
    /// directly, as the paper's controller does.
    #[serde(rename = "ax_filter_ms", deserialize_with = "units::ms")]
    pub ax_filter_s: f64,
}

impl Validate for PitchGains {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.non_negative("kp", self.kp)?;
        ctx.non_negative("ki", self.ki)?;
        ctx.non_negative("kd", self.kd)
    }
}

impl Validate for Supervisor {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        self.front.validate(&ctx.sub("front"))?;
        self.rear.validate(&ctx.sub("rear"))?;
        ctx.range("pitch_reference_deg", self.pitch_reference_rad.to_degrees(), -5.0, 5.0)?;
        ctx.range("theta_max_deg", self.theta_max_rad.to_degrees(), 1.0, 180.0)?;
        ctx.range("theta_offset_deg", self.theta_offset_rad.to_degrees(), 0.0, 180.0)?;
        ctx.positive("ax_th1_s2_per_m", self.ax_th1_s2_per_m)?;
        ctx.range("ax_th2_mps2", self.ax_th2_mps2, 0.0, 20.0)?;
        ctx.range("ax_filter_ms", self.ax_filter_s * 1e3, 0.0, 2000.0)
    }
}
