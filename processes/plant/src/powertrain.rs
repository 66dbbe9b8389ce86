//! Rear-wheel-drive powertrain and brakes: engine torque/power envelope at
//! the differential carrier (ideal gear selection), open differential with
//! a viscous coupling, and brake torques smoothed at zero wheel speed.

use savgs_config::vehicle::{Brakes, Powertrain};

/// sgn(w) * min(1, |w| / w_th): the smoothed sign of eq. (5b), also used for
/// brakes and rolling resistance so that the car comes to rest smoothly.
pub fn smooth_sign(w: f64, w_th: f64) -> f64 {
    (w / w_th).clamp(-1.0, 1.0)
}

/// Maximum drive torque at the differential carrier at carrier speed `w_c`
/// [N m]: min(T_max i_1 i_f, P_max / |w_c|) * eta.
pub fn carrier_torque_max(p: &Powertrain, w_c: f64) -> f64 {
    let t_low = p.engine_max_torque_nm * p.first_gear_ratio * p.final_drive_ratio;
    let t_pow = p.engine_max_power_w / w_c.abs().max(1e-9);
    t_low.min(t_pow) * p.driveline_efficiency
}

/// Drive torque on each rear wheel from the carrier torque `t_c` and the
/// viscous coupling: (left, right) [N m].
pub fn rear_wheel_torques(p: &Powertrain, t_c: f64, w_left: f64, w_right: f64) -> (f64, f64) {
    let t_v = p.diff_viscous_nm_s_per_rad * (w_left - w_right);
    (0.5 * t_c - t_v, 0.5 * t_c + t_v)
}

/// Brake torque on one wheel at pedal `brake` (0..1), opposing its spin,
/// with the anti-lock fade on the wheel's longitudinal slip `kappa`.
pub fn brake_torque(b: &Brakes, front: bool, brake: f64, w: f64, kappa: f64) -> f64 {
    -brake_torque_magnitude(b, front, brake, kappa) * smooth_sign(w, b.smoothing_rad_s)
}

/// The brake torque a wheel sees outside the fade band at zero wheel speed
/// [N m], >= 0: full torque times the pedal times the anti-lock fade.
pub fn brake_torque_magnitude(b: &Brakes, front: bool, brake: f64, kappa: f64) -> f64 {
    let abs = ((b.abs_slip_end + kappa) / (b.abs_slip_end - b.abs_slip_start)).clamp(0.0, 1.0);
    b.wheel_max_torque_nm(front) * brake * abs
}

#[cfg(test)]
mod tests {
    use super::*;
    use savgs_config::Preset;
    use std::path::Path;

    #[test]
    fn envelope_is_power_limited_at_speed() {
        let p = Preset::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/presets/sports-car")).unwrap();
        let pt = &p.vehicle.powertrain;
        let w = 80.0;
        assert!((carrier_torque_max(pt, w) * w - pt.engine_max_power_w * pt.driveline_efficiency).abs() < 1e-6);
        assert!(carrier_torque_max(pt, 0.0) > 5000.0);
        let (l, r) = rear_wheel_torques(pt, 100.0, 10.0, 10.0);
        assert_eq!((l, r), (50.0, 50.0));
        assert_eq!(brake_torque(&p.vehicle.brakes, true, 1.0, 0.0, 0.0), 0.0);
        assert!(brake_torque(&p.vehicle.brakes, true, 1.0, 5.0, 0.0) < 0.0);
        assert_eq!(brake_torque(&p.vehicle.brakes, true, 1.0, 5.0, -0.2), 0.0);
    }
}
