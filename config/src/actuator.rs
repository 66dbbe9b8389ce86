//! SAVGS actuator parameters: single link, PMSM, bridge, gearbox (paper
//! Table II) and the drive's inner loops B, C1, C2 (Table III). File:
//! `actuator.toml`.
//!
//! The drive issue extends this module with limits, rates and the rest.

use crate::{units, ConfigError, Ctx, Validate};
use serde::Deserialize;

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    /// Single-link length, front [m] (Table II: 15 mm).
    #[serde(rename = "link_length_front_mm", deserialize_with = "units::mm")]
    pub link_length_front_m: f64,
    /// Single-link length, rear [m] (Table II: 11 mm).
    #[serde(rename = "link_length_rear_mm", deserialize_with = "units::mm")]
    pub link_length_rear_m: f64,
    /// Pole pairs n_pp (Table II: 4).
    pub pole_pairs: u32,
    /// Gear ratio G (Table II: 40).
    pub gear_ratio: f64,
    /// Gearbox efficiency eta_gbx (Table II: 0.90).
    pub gearbox_efficiency: f64,
    /// PMSM rotor inertia [kg m^2] (not in the paper; see actuator.toml).
    #[serde(rename = "rotor_inertia_kg_cm2", deserialize_with = "units::kg_cm2")]
    pub rotor_inertia_kgm2: f64,
    /// Gearbox inertia seen at its high-speed shaft [kg m^2] (not in the paper).
    #[serde(rename = "gearbox_inertia_kg_cm2", deserialize_with = "units::kg_cm2")]
    pub gearbox_inertia_kgm2: f64,
    /// Single-link inertia about its pivot G [kg m^2] (not in the paper).
    #[serde(rename = "link_inertia_kg_cm2", deserialize_with = "units::kg_cm2")]
    pub link_inertia_kgm2: f64,
    /// PMSM friction torque T_f [N m] (Table II: 0.026).
    pub friction_torque_nm: f64,
    /// PMSM windage coefficient c_w [N m s/rad] (Table II: 3.82e-5).
    pub windage_nm_s_per_rad: f64,
    /// Speed w_th below which sgn(w) of eq. (5b) is smoothed [rad/s] (rotor side).
    pub friction_smoothing_rad_s: f64,
}

impl Validate for Actuator {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.range("link_length_front_mm", self.link_length_front_m * 1e3, 1.0, 100.0)?;
        ctx.range("link_length_rear_mm", self.link_length_rear_m * 1e3, 1.0, 100.0)?;
        if !(1..=64).contains(&self.pole_pairs) {
            return Err(ctx.invalid("pole_pairs", self.pole_pairs, "must be in [1, 64]"));
        }
        ctx.range("gear_ratio", self.gear_ratio, 1.0, 1000.0)?;
        ctx.range("gearbox_efficiency", self.gearbox_efficiency, 0.01, 1.0)?;
        ctx.range("rotor_inertia_kg_cm2", self.rotor_inertia_kgm2 * 1e4, 1e-3, 1e3)?;
        ctx.range("gearbox_inertia_kg_cm2", self.gearbox_inertia_kgm2 * 1e4, 0.0, 1e3)?;
        ctx.range("link_inertia_kg_cm2", self.link_inertia_kgm2 * 1e4, 0.0, 1e5)?;
        ctx.non_negative("friction_torque_nm", self.friction_torque_nm)?;
        ctx.non_negative("windage_nm_s_per_rad", self.windage_nm_s_per_rad)?;
        ctx.positive("friction_smoothing_rad_s", self.friction_smoothing_rad_s)
    }
}
