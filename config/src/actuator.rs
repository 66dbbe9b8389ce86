//! SAVGS actuator parameters: single link, PMSM, bridge, gearbox (paper
//! Table II), the drive's inner loops B, C1, C2 (Table III), the limits of
//! paper Fig. 11 (eqs. 22-25) and the drive's current-loop rate. File:
//! `actuator.toml`.

use crate::{units, ConfigError, Ctx, Validate};
use serde::Deserialize;

/// PID gains `[Kp, Ki, Kd]` of the position loop B: q-axis magnetizing
/// current [A] per link-angle error [rad] (Kp), per error integral [rad s]
/// (Ki), per error rate [rad/s] (Kd).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
}

/// PI gains `[Kp, Ki]` of a current loop (C1 or C2; Table III gives Kd = 0):
/// modulation index per current error [1/A] (Kp) and per error integral
/// [1/(A s)] (Ki).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentGains {
    pub kp: f64,
    pub ki: f64,
}

/// When the generating speed limit w_g_max of eq. (23a) applies instead of
/// the motoring one, w_m_max.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GeneratingLimitMode {
    /// Whenever the PMSM generates, or the load on the link drives it the
    /// way it turns (an overhauling load, which the PMSM must brake to
    /// hold the speed), whatever the momentary torque.
    OverhaulingLoad,
    /// Only when the torque the position loop commands generates (the
    /// literal sign of w_hss T_hss of the commanded torque).
    CommandedTorque,
}

/// What the drive's hardware connects to the motor's phases while the drive
/// is dead, hung or switched off (normally-closed contacts that the live
/// drive holds open): the safe state of an unpowered corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SafeState {
    /// Nothing: the phases are open; only friction, windage and iron loss
    /// brake the rotor.
    OpenPhases,
    /// The three phases shorted together (active short circuit).
    ShortCircuit,
    /// A star of three dynamic-braking resistors of `braking_resistance_ohm`
    /// each across the phases.
    BrakingResistor,
}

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

    /// Phase inductance L_s = L_line-line / 2 [H] (Table II: 2.05 mH).
    #[serde(rename = "stator_inductance_mh", deserialize_with = "units::mh")]
    pub stator_inductance_h: f64,
    /// Phase resistance R_s = R_line-line / 2 [ohm] (Table II: 0.91).
    pub stator_resistance_ohm: f64,
    /// Iron-loss resistance R_i of eqs. (2)-(3) [ohm] (Table II: 250).
    pub iron_loss_resistance_ohm: f64,
    /// Magnet flux linkage lam_af [V s/rad] (Table II: 61.8 mV s/rad).
    #[serde(rename = "magnet_flux_mv_s_per_rad", deserialize_with = "units::mv_s_per_rad")]
    pub magnet_flux_v_s_per_rad: f64,
    /// Stray-load-loss coefficient K_s of eq. (5a) [V s/rad] (Table II: 4.6 mV s/rad).
    #[serde(rename = "stray_loss_mv_s_per_rad", deserialize_with = "units::mv_s_per_rad")]
    pub stray_loss_v_s_per_rad: f64,
    /// Rated shaft power of the PMSM at 160 V [W] (Table II: 0.70 kW).
    #[serde(rename = "rated_power_kw", deserialize_with = "units::kw")]
    pub rated_power_w: f64,
    /// Rated speed of the PMSM at 160 V [rad/s] (Table II: 2500 rpm).
    #[serde(rename = "rated_speed_rpm", deserialize_with = "units::rpm")]
    pub rated_speed_rad_s: f64,

    /// Bridge efficiency eta_bridge of eq. (25) (not in the paper).
    pub bridge_efficiency: f64,
    /// DC bus voltage V_DC [V] (paper section V: 160 V).
    pub dc_bus_voltage_v: f64,
    /// Soft power limit P_max per actuator of eq. (25) [W] (paper: 500 W).
    pub power_limit_w: f64,

    /// Continuous phase-current amplitude limit I_max of eq. (22a) [A].
    pub current_continuous_a: f64,
    /// Peak phase-current amplitude limit I_max of eq. (22a) [A].
    pub current_peak_a: f64,
    /// Continuous link-torque limit T_lss_max of eq. (22b) [N m] (Table II: 89-97).
    pub link_torque_continuous_nm: f64,
    /// Peak link-torque limit T_lss_max of eq. (22b) [N m] (Table II: 205).
    pub link_torque_peak_nm: f64,
    /// Guard band of Sat B2: the drive aims its torque bound this fraction
    /// below T_lss_max so that the period-mean link torque, including the
    /// current loops' transients, never exceeds the rating [%].
    pub link_torque_guard_band_percent: f64,
    /// |a_x| up to which the limits stay at their continuous values [m/s^2].
    pub limit_blend_start_mps2: f64,
    /// |a_x| at the middle of the continuous-to-peak blend of the limits [m/s^2].
    pub limit_blend_mid_mps2: f64,
    /// Steepness of that blend (the a_x,th1 of an eq. (21a)-like arctangent) [s^2/m].
    pub limit_blend_steepness_s2_per_m: f64,
    /// |a_x| from which the limits are at their peak values [m/s^2].
    pub limit_blend_full_mps2: f64,

    /// Highest mechanical input speed of PMSM and gearbox [rad/s] (the
    /// end of the gearbox envelopes of Fig. 9).
    #[serde(rename = "max_input_speed_rpm", deserialize_with = "units::rpm")]
    pub max_input_speed_rad_s: f64,
    /// Motoring speed limit w_m_max of eq. (23a), high-speed shaft [rad/s].
    #[serde(rename = "motoring_speed_limit_rpm", deserialize_with = "units::rpm")]
    pub motoring_speed_limit_rad_s: f64,
    /// Generating speed limit w_g_max of eq. (23a), high-speed shaft [rad/s].
    #[serde(rename = "generating_speed_limit_rpm", deserialize_with = "units::rpm")]
    pub generating_speed_limit_rad_s: f64,
    /// When w_g_max rather than w_m_max bounds the speed (eq. 23a).
    pub generating_limit_mode: GeneratingLimitMode,
    /// Speed-limit feedback gain K_w of eq. (23b) [A s/rad] (paper: 2).
    pub speed_feedback_gain_a_s_per_rad: f64,
    /// Power threshold P_th of eq. (7), high-speed shaft [W].
    pub gearbox_mode_threshold_w: f64,

    /// The safe state of an unpowered drive.
    pub safe_state: SafeState,
    /// Resistance per phase of the dynamic-braking resistor star [ohm]
    /// (used by `safe_state = "braking-resistor"`).
    pub braking_resistance_ohm: f64,

    /// Rate of the current loops C1/C2 and of the electrical model [Hz];
    /// an integer multiple of the actuator rate (sim.toml).
    #[serde(rename = "current_loop_rate_khz", deserialize_with = "units::khz")]
    pub current_loop_rate_hz: f64,
    /// Position loop B (Table III: [200.0, 1064.4, 8.35]).
    pub position_loop: PositionGains,
    /// d-axis current loop C1 (Table III: [0.5995, 276.983, 0]).
    pub current_loop_d: CurrentGains,
    /// q-axis current loop C2 (Table III: [0.05995, 27.6984, 0]).
    pub current_loop_q: CurrentGains,
}

impl Validate for PositionGains {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.non_negative("kp", self.kp)?;
        ctx.non_negative("ki", self.ki)?;
        ctx.non_negative("kd", self.kd)
    }
}

impl Validate for CurrentGains {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.positive("kp", self.kp)?;
        ctx.non_negative("ki", self.ki)
    }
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
        ctx.positive("friction_smoothing_rad_s", self.friction_smoothing_rad_s)?;

        ctx.range("stator_inductance_mh", self.stator_inductance_h * 1e3, 1e-3, 1e3)?;
        ctx.range("stator_resistance_ohm", self.stator_resistance_ohm, 1e-4, 100.0)?;
        ctx.range("iron_loss_resistance_ohm", self.iron_loss_resistance_ohm, 1.0, 1e6)?;
        ctx.range("magnet_flux_mv_s_per_rad", self.magnet_flux_v_s_per_rad * 1e3, 1e-2, 1e4)?;
        let lam_mv = self.magnet_flux_v_s_per_rad * 1e3;
        ctx.non_negative("stray_loss_mv_s_per_rad", self.stray_loss_v_s_per_rad)?;
        if self.stray_loss_v_s_per_rad * 1e3 >= lam_mv {
            return Err(ctx.invalid(
                "stray_loss_mv_s_per_rad",
                self.stray_loss_v_s_per_rad * 1e3,
                format!("must be below magnet_flux_mv_s_per_rad = {lam_mv} (K_t = lam_af - K_s > 0)"),
            ));
        }
        ctx.range("rated_power_kw", self.rated_power_w * 1e-3, 1e-3, 1e3)?;
        ctx.range("rated_speed_rpm", self.rated_speed_rad_s * 30.0 / std::f64::consts::PI, 1.0, 1e5)?;

        ctx.range("bridge_efficiency", self.bridge_efficiency, 0.5, 1.0)?;
        ctx.range("dc_bus_voltage_v", self.dc_bus_voltage_v, 1.0, 2000.0)?;
        ctx.range("power_limit_w", self.power_limit_w, 1.0, 1e5)?;

        ctx.range("current_continuous_a", self.current_continuous_a, 0.01, 1e4)?;
        ctx.range("current_peak_a", self.current_peak_a, 0.01, 1e4)?;
        if self.current_peak_a < self.current_continuous_a {
            return Err(ctx.invalid("current_peak_a", self.current_peak_a, "must be >= current_continuous_a"));
        }
        ctx.range("link_torque_continuous_nm", self.link_torque_continuous_nm, 0.01, 1e5)?;
        ctx.range("link_torque_peak_nm", self.link_torque_peak_nm, 0.01, 1e5)?;
        if self.link_torque_peak_nm < self.link_torque_continuous_nm {
            return Err(ctx.invalid("link_torque_peak_nm", self.link_torque_peak_nm, "must be >= link_torque_continuous_nm"));
        }
        ctx.range("link_torque_guard_band_percent", self.link_torque_guard_band_percent, 0.0, 10.0)?;
        ctx.range("limit_blend_start_mps2", self.limit_blend_start_mps2, 0.0, 50.0)?;
        ctx.range("limit_blend_mid_mps2", self.limit_blend_mid_mps2, 0.0, 50.0)?;
        ctx.range("limit_blend_steepness_s2_per_m", self.limit_blend_steepness_s2_per_m, 1e-3, 1e3)?;
        ctx.range("limit_blend_full_mps2", self.limit_blend_full_mps2, 0.1, 50.0)?;
        if self.limit_blend_full_mps2 <= self.limit_blend_start_mps2 {
            return Err(ctx.invalid(
                "limit_blend_full_mps2",
                self.limit_blend_full_mps2,
                format!("must be greater than limit_blend_start_mps2 = {}", self.limit_blend_start_mps2),
            ));
        }

        ctx.range("max_input_speed_rpm", self.max_input_speed_rad_s * 30.0 / std::f64::consts::PI, 1.0, 1e5)?;
        ctx.range("motoring_speed_limit_rpm", self.motoring_speed_limit_rad_s * 30.0 / std::f64::consts::PI, 1.0, 1e5)?;
        if self.motoring_speed_limit_rad_s > self.max_input_speed_rad_s {
            return Err(ctx.invalid(
                "motoring_speed_limit_rpm",
                self.motoring_speed_limit_rad_s * 30.0 / std::f64::consts::PI,
                "must not exceed max_input_speed_rpm",
            ));
        }
        ctx.range("generating_speed_limit_rpm", self.generating_speed_limit_rad_s * 30.0 / std::f64::consts::PI, 1.0, 1e5)?;
        if self.generating_speed_limit_rad_s > self.motoring_speed_limit_rad_s {
            return Err(ctx.invalid(
                "generating_speed_limit_rpm",
                self.generating_speed_limit_rad_s * 30.0 / std::f64::consts::PI,
                "must not exceed motoring_speed_limit_rpm (eq. 23a: w_g_max < w_m_max)",
            ));
        }
        ctx.non_negative("speed_feedback_gain_a_s_per_rad", self.speed_feedback_gain_a_s_per_rad)?;
        ctx.range("gearbox_mode_threshold_w", self.gearbox_mode_threshold_w, 1e-6, 1e3)?;

        ctx.range("braking_resistance_ohm", self.braking_resistance_ohm, 1e-3, 1e6)?;

        ctx.range("current_loop_rate_khz", self.current_loop_rate_hz * 1e-3, 1.0, 1000.0)?;
        self.position_loop.validate(&ctx.sub("position_loop"))?;
        self.current_loop_d.validate(&ctx.sub("current_loop_d"))?;
        self.current_loop_q.validate(&ctx.sub("current_loop_q"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn shipped() -> String {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("presets/sports-car/actuator.toml");
        std::fs::read_to_string(path).unwrap()
    }

    #[test]
    fn shipped_actuator_parses_to_si() {
        let a: Actuator = crate::parse_str(&shipped(), Path::new("actuator.toml")).unwrap();
        assert!((a.stator_inductance_h - 2.05e-3).abs() < 1e-12);
        assert!((a.magnet_flux_v_s_per_rad - 0.0618).abs() < 1e-12);
        assert!((a.stray_loss_v_s_per_rad - 0.0046).abs() < 1e-12);
        assert!((a.rated_power_w - 700.0).abs() < 1e-9);
        assert!((a.rated_speed_rad_s - 2500.0 * std::f64::consts::PI / 30.0).abs() < 1e-9);
        assert!((a.current_loop_rate_hz - 40_000.0).abs() < 1e-6);
        // The paper's generator limit, ~5 rad/s at the link.
        let w_g_link = a.generating_speed_limit_rad_s / a.gear_ratio;
        assert!((w_g_link - 5.0).abs() < 0.05, "{w_g_link}");
        assert_eq!(a.position_loop, PositionGains { kp: 200.0, ki: 1064.4, kd: 8.35 });
        assert_eq!(a.safe_state, SafeState::BrakingResistor);
    }

    #[test]
    fn rejects_unknown_key_and_bad_values() {
        let text = shipped() + "\nsurprise = 1.0\n";
        assert!(matches!(crate::parse_str::<Actuator>(&text, Path::new("actuator.toml")), Err(ConfigError::Parse { .. })));
        let text = shipped().replace("current_peak_a = 24.0", "current_peak_a = 4.0");
        let err = crate::parse_str::<Actuator>(&text, Path::new("actuator.toml")).unwrap_err();
        assert!(err.to_string().contains("current_peak_a"), "{err}");
        let text = shipped().replace("safe_state = \"braking-resistor\"", "safe_state = \"brake\"");
        let err = crate::parse_str::<Actuator>(&text, Path::new("actuator.toml")).unwrap_err();
        assert!(err.to_string().contains("safe_state"), "{err}");
        let text = shipped().replace("generating_speed_limit_rpm = 1910.0", "generating_speed_limit_rpm = 9000.0");
        let err = crate::parse_str::<Actuator>(&text, Path::new("actuator.toml")).unwrap_err();
        assert!(err.to_string().contains("generating_speed_limit_rpm"), "{err}");
    }
}
