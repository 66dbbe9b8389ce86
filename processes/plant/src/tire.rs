//! Pacejka Magic Formula tire with combined slip, transient slip
//! (relaxation lengths) and low-speed contact damping, so that it behaves
//! from standstill. The radial spring-damper lives in the plant (it is a
//! force along the wheel-centre height).

use savgs_config::vehicle::Tire;

/// Magic Formula: D sin(C atan(B x - E (B x - atan(B x)))).
fn magic(x: f64, b: f64, c: f64, d: f64, e: f64) -> f64 {
    // No slip, no force (and no transcendentals): the same signed zero.
    if x == 0.0 {
        return x;
    }
    let bx = b * x;
    // E = 0 (a common fit) needs no inner arctangent: the same value.
    let arg = if e == 0.0 { bx } else { bx - e * (bx - bx.atan()) };
    d * (c * arg.atan()).sin()
}

/// Contact forces of one tire in the wheel's heading frame [N].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForce {
    pub fx: f64,
    pub fy: f64,
}

/// Longitudinal and lateral force from the transient slips.
/// `kappa`: longitudinal slip state (positive driving); `slip_y`: lateral
/// slip state, tan(alpha) with the sign of the force it produces;
/// `fz`: radial load; `v_sx`, `v_sy`: contact slip velocities; `v_x`:
/// forward speed of the wheel centre.
pub fn forces(t: &Tire, kappa: f64, slip_y: f64, fz: f64, v_sx: f64, v_sy: f64, v_x: f64) -> ContactForce {
    if fz <= 0.0 {
        return ContactForce::default();
    }
    let dfz = (fz - t.nominal_load_n) / t.nominal_load_n;
    let mu_scale = (1.0 + t.load_sensitivity * dfz).max(0.2);
    let dx = t.mu_x * mu_scale * fz;
    let dy = t.mu_y * mu_scale * fz;
    let bx = t.slip_stiffness_x * fz / (t.shape_x * dx);
    let by = t.cornering_stiffness_y * fz / (t.shape_y * dy);
    let fx0 = magic(kappa, bx, t.shape_x, dx, t.curvature_x);
    let fy0 = magic(slip_y, by, t.shape_y, dy, t.curvature_y);
    // Combined slip: cosine weighting functions with C = 1 (Pacejka 2002,
    // without shifts): G = cos(atan(B s)) = 1 / sqrt(1 + (B s)^2).
    let gx = 1.0 / (1.0 + (t.combined_b_x_alpha * slip_y).powi(2)).sqrt();
    let gy = 1.0 / (1.0 + (t.combined_b_y_kappa * kappa).powi(2)).sqrt();
    let c = contact_damping(t, fz, v_x);
    ContactForce { fx: gx * fx0 - c * v_sx, fy: gy * fy0 - c * v_sy }
}

/// [`forces`] without the low-speed contact damping (which the plant then
/// applies implicitly, see `Plant::step`).
pub fn forces_undamped(t: &Tire, kappa: f64, slip_y: f64, fz: f64, v_x: f64) -> ContactForce {
    forces(t, kappa, slip_y, fz, 0.0, 0.0, v_x)
}

/// Low-speed damping of the contact [N s/m] on both slip speeds, faded out
/// linearly up to `low_speed`: it gives the contact the damping that the
/// transient slip loses as the speed goes to zero.
pub fn contact_damping(t: &Tire, fz: f64, v_x: f64) -> f64 {
    if fz <= 0.0 {
        return 0.0;
    }
    let w = (1.0 - v_x.abs() / t.low_speed_mps).max(0.0);
    t.low_speed_damping_s_per_m * fz * w
}

/// Transient slip, first-order relaxation (Pacejka, Tire and Vehicle
/// Dynamics, ch. 7): sigma ds/dt + |V_x| s = -V_s. At standstill the state
/// is the contact deflection divided by sigma, a spring, not a division by
/// zero. Returns (d kappa/dt, d slip_y/dt).
pub fn slip_rates(t: &Tire, kappa: f64, slip_y: f64, v_sx: f64, v_sy: f64, v_x: f64) -> (f64, f64) {
    ((-v_sx - v_x.abs() * kappa) / t.relaxation_x_m, (-v_sy - v_x.abs() * slip_y) / t.relaxation_y_m)
}

/// The steady longitudinal slip that gives force `fx` at load `fz` (pure
/// slip), by bisection on the rising branch of the Magic Formula.
pub fn steady_kappa(t: &Tire, fx: f64, fz: f64) -> f64 {
    let (mut lo, mut hi) = (-0.1, 0.1);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if forces(t, mid, 0.0, fz, 0.0, 0.0, 1e9).fx < fx {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use savgs_config::Preset;
    use std::path::Path;

    fn tire() -> Tire {
        Preset::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/presets/sports-car")).unwrap().vehicle.tire
    }

    #[test]
    fn peak_friction_and_slip_stiffness() {
        let t = tire();
        let fz = t.nominal_load_n;
        let peak = (0..2000).map(|i| forces(&t, i as f64 * 1e-4, 0.0, fz, 0.0, 0.0, 30.0).fx).fold(0.0, f64::max);
        assert!((peak / fz - t.mu_x).abs() < 1e-3, "peak {peak}");
        let k = forces(&t, 1e-6, 0.0, fz, 0.0, 0.0, 30.0).fx / 1e-6;
        assert!((k / fz - t.slip_stiffness_x).abs() < 1e-3 * t.slip_stiffness_x);
        // Combined slip reduces the longitudinal force.
        let pure = forces(&t, 0.05, 0.0, fz, 0.0, 0.0, 30.0).fx;
        let comb = forces(&t, 0.05, 0.05, fz, 0.0, 0.0, 30.0).fx;
        assert!(comb < pure && comb > 0.0);
        // No load, no force.
        assert_eq!(forces(&t, 0.1, 0.1, 0.0, 1.0, 1.0, 0.0), ContactForce::default());
        let kap = steady_kappa(&t, 1000.0, fz);
        assert!((forces(&t, kap, 0.0, fz, 0.0, 0.0, 30.0).fx - 1000.0).abs() < 1e-6);
    }
}
