//! Surface-mounted PMSM in the rotor dq0 frame with iron loss (paper
//! eqs. 2-5), amplitude-invariant transform, L_d = L_q = L_s.
//!
//! States are the magnetizing currents i_dm, i_qm. The back-EMF constant K_e
//! enters only the speed voltage (the magnet flux itself is constant), so
//! d lam_dm/dt = L_s d i_dm/dt in eq. (3a).

use savgs_config::actuator::Actuator;

/// Electrical parameters of the PMSM (Table II) in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pmsm {
    /// Pole pairs n_pp.
    pub pole_pairs: f64,
    /// Phase inductance L_s [H].
    pub l_s: f64,
    /// Phase resistance R_s [ohm].
    pub r_s: f64,
    /// Iron-loss resistance R_i [ohm].
    pub r_i: f64,
    /// Gamma = 1 + R_s / R_i.
    pub gamma: f64,
    /// Magnet flux linkage lam_af [V s/rad].
    pub lam_af: f64,
    /// Stray-load degrading coefficient K_s [V s/rad].
    pub k_s: f64,
    /// Friction torque T_f [N m].
    pub t_f: f64,
    /// Windage c_w [N m s/rad].
    pub c_w: f64,
    /// Smoothing speed w_th of sgn(w) in eq. (5b) [rad/s].
    pub w_th: f64,
    /// What follows from the parameters, computed once.
    derived: Derived,
}

/// 1 / R_i, 1 / w_th, 1 / (Gamma L_s) and R_s / (Gamma L_s) (the substep
/// multiplies where it would divide), K_t and 3/2 n_pp K_t of eq. (5a).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Derived {
    inv_r_i: f64,
    inv_w_th: f64,
    inv_gl: f64,
    r_s_over_gl: f64,
    k_t: f64,
    torque_per_amp: f64,
}

/// The magnetizing currents, the electrical states [A].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Currents {
    pub i_dm: f64,
    pub i_qm: f64,
}

/// Everything at the midpoint of one integration step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Midpoint {
    pub i_dm: f64,
    pub i_qm: f64,
    /// Derivatives of the magnetizing currents over the step [A/s].
    pub di_dm: f64,
    pub di_qm: f64,
    /// Terminal currents of eq. (3) [A].
    pub i_d: f64,
    pub i_q: f64,
    /// Voltages across the magnetizing branch (L_s parallel R_i) [V].
    pub e_d: f64,
    pub e_q: f64,
}

/// Steady state with zero d-axis magnetizing current (the controller's aim).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyState {
    pub v_d: f64,
    pub v_q: f64,
    pub i_d: f64,
    pub i_q: f64,
}

impl Pmsm {
    pub fn from_actuator(a: &Actuator) -> Pmsm {
        Pmsm {
            pole_pairs: a.pole_pairs as f64,
            l_s: a.stator_inductance_h,
            r_s: a.stator_resistance_ohm,
            r_i: a.iron_loss_resistance_ohm,
            gamma: 1.0 + a.stator_resistance_ohm / a.iron_loss_resistance_ohm,
            lam_af: a.magnet_flux_v_s_per_rad,
            k_s: a.stray_loss_v_s_per_rad,
            t_f: a.friction_torque_nm,
            c_w: a.windage_nm_s_per_rad,
            w_th: a.friction_smoothing_rad_s,
            derived: Derived::default(),
        }
        .with_reciprocals()
    }

    /// Sets the cached reciprocals and constants from the parameters.
    fn with_reciprocals(self) -> Pmsm {
        let gl = self.gamma * self.l_s;
        let k_t = self.lam_af - self.k_s;
        let derived = Derived {
            inv_r_i: 1.0 / self.r_i,
            inv_w_th: 1.0 / self.w_th,
            inv_gl: 1.0 / gl,
            r_s_over_gl: self.r_s / gl,
            k_t,
            torque_per_amp: 1.5 * self.pole_pairs * k_t,
        };
        Pmsm { derived, ..self }
    }

    /// Torque constant K_t = lam_af - K_s (eq. 5a) [V s/rad].
    pub fn k_t(&self) -> f64 {
        self.derived.k_t
    }

    /// dT_em / d i_qm = 3/2 n_pp K_t [N m/A] (eq. 5a).
    pub fn torque_per_amp(&self) -> f64 {
        self.derived.torque_per_amp
    }

    /// Back-EMF constant K_e (eq. 5): lam_af motoring, lam_af - K_s
    /// regenerating. `mode` is the electromagnetic power mode (eq. 7 applied
    /// to w_r T_em): K_e = K_t + K_s max(0, mode), so K_e does not jump where
    /// the power changes sign and the stray loss 3/2 n_pp (K_e - K_t) w_r i_qm
    /// is never negative.
    pub fn back_emf_constant(&self, mode: f64) -> f64 {
        self.k_t() + self.k_s * mode.clamp(0.0, 1.0)
    }

    /// Electromagnetic torque T_em = 3/2 n_pp K_t i_qm (eq. 5a) [N m].
    pub fn em_torque(&self, i_qm: f64) -> f64 {
        self.torque_per_amp() * i_qm
    }

    /// Mechanical loss torque sgn(w_r)(T_f + c_w |w_r|) of eq. (5b), with
    /// sgn smoothed as sgn(w) min(1, |w|/w_th) [N m].
    pub fn drag_torque(&self, w_r: f64) -> f64 {
        let s = (w_r * self.derived.inv_w_th).clamp(-1.0, 1.0);
        s * (self.t_f + self.c_w * w_r.abs())
    }

    /// Output torque T_out = T_em - sgn(w_r)(T_f + c_w |w_r|) (eq. 5b) [N m].
    pub fn output_torque(&self, i_qm: f64, w_r: f64) -> f64 {
        self.em_torque(i_qm) - self.drag_torque(w_r)
    }

    /// One step of eqs. (2a)-(2b) by the implicit midpoint rule, with the
    /// voltages held and the rotor speed `w_r_mid` taken at the midpoint of
    /// the step. The rule is A-stable and second order, and it keeps the
    /// magnetic energy books exact: for the quadratic E = 3/4 L_s |i_m|^2,
    /// E(x1) - E(x0) = h dE/dt(x_mid) holds exactly, so every power
    /// evaluated at the midpoint (eqs. 3-5) integrates to a closed balance.
    /// Returns the midpoint quantities, eq. (3) included; `x` becomes x1.
    pub fn advance(&self, x: &mut Currents, v_d: f64, v_q: f64, w_r_mid: f64, k_e: f64, h: f64) -> Midpoint {
        let w_e = self.pole_pairs * w_r_mid;
        // f(x) = A x + c with A = [[-a, b], [-b, -a]], a = R_s / (Gamma L_s).
        let a = self.derived.r_s_over_gl;
        let b = w_e; // Gamma w_e L_s / (Gamma L_s)
        let c_d = v_d * self.derived.inv_gl;
        let c_q = (v_q - self.gamma * w_e * k_e) * self.derived.inv_gl;
        let f_d = -a * x.i_dm + b * x.i_qm + c_d;
        let f_q = -b * x.i_dm - a * x.i_qm + c_q;
        // (I - h A / 2) delta = h f(x0); I - hA/2 = [[p, -q], [q, p]].
        // delta / h = (I - h A / 2)^-1 f(x0): the step's mean derivative.
        let p = 1.0 + 0.5 * h * a;
        let q = 0.5 * h * b;
        let inv_det = 1.0 / (p * p + q * q);
        let di_dm = inv_det * (p * f_d + q * f_q);
        let di_qm = inv_det * (p * f_q - q * f_d);
        let (dd, dq) = (h * di_dm, h * di_qm);
        let mid = Currents { i_dm: x.i_dm + 0.5 * dd, i_qm: x.i_qm + 0.5 * dq };
        x.i_dm += dd;
        x.i_qm += dq;
        self.branch(mid, di_dm, di_qm, w_e, k_e)
    }

    /// Eq. (3): terminal currents from the magnetizing currents, their
    /// derivatives and the speed voltages.
    fn branch(&self, m: Currents, di_dm: f64, di_qm: f64, w_e: f64, k_e: f64) -> Midpoint {
        let lam_dm = self.l_s * m.i_dm + k_e;
        let lam_qm = self.l_s * m.i_qm;
        let e_d = self.l_s * di_dm - w_e * lam_qm;
        let e_q = w_e * lam_dm + self.l_s * di_qm;
        Midpoint {
            i_dm: m.i_dm,
            i_qm: m.i_qm,
            di_dm,
            di_qm,
            i_d: m.i_dm + e_d * self.derived.inv_r_i,
            i_q: m.i_qm + e_q * self.derived.inv_r_i,
            e_d,
            e_q,
        }
    }

    /// Terminal currents at the end of a step, from the end state and the
    /// step's mean derivative (telemetry).
    pub fn terminal_currents(&self, x: Currents, di_dm: f64, di_qm: f64, w_r: f64, k_e: f64) -> (f64, f64) {
        let m = self.branch(x, di_dm, di_qm, self.pole_pairs * w_r, k_e);
        (m.i_d, m.i_q)
    }

    /// Steady state of eqs. (2)-(3) at rotor speed `w_r` with i_dm = 0 and
    /// the given i_qm: v_d = -Gamma w_e L_s i_qm, v_q = R_s i_qm + Gamma w_e K_e,
    /// i_d = -w_e L_s i_qm / R_i, i_q = i_qm + w_e K_e / R_i.
    pub fn steady_state(&self, i_qm: f64, w_r: f64, k_e: f64) -> SteadyState {
        let w_e = self.pole_pairs * w_r;
        SteadyState {
            v_d: -self.gamma * w_e * self.l_s * i_qm,
            v_q: self.r_s * i_qm + self.gamma * w_e * k_e,
            i_d: -w_e * self.l_s * i_qm / self.r_i,
            i_q: i_qm + w_e * k_e / self.r_i,
        }
    }

    /// Bridge power 3/2 (v_d i_d + v_q i_q) (eq. 4c) [W].
    pub fn bridge_power(v_d: f64, v_q: f64, i_d: f64, i_q: f64) -> f64 {
        1.5 * (v_d * i_d + v_q * i_q)
    }

    /// Copper loss 3/2 R_s (i_d^2 + i_q^2) [W] (currents of eq. 4b).
    pub fn copper_loss(&self, m: &Midpoint) -> f64 {
        1.5 * self.r_s * (m.i_d * m.i_d + m.i_q * m.i_q)
    }

    /// Core loss 3/2 (e_d^2 + e_q^2) / R_i [W]: the current through R_i of eq. (3).
    pub fn core_loss(&self, m: &Midpoint) -> f64 {
        1.5 * (m.e_d * m.e_d + m.e_q * m.e_q) * self.derived.inv_r_i
    }

    /// Stray loss 3/2 n_pp (K_e - K_t) w_r i_qm [W]: the speed voltage K_e
    /// draws more power than the torque K_t delivers (eq. 5); zero when
    /// fully regenerating, where K_e = K_t.
    pub fn stray_loss(&self, i_qm: f64, w_r: f64, k_e: f64) -> f64 {
        1.5 * self.pole_pairs * (k_e - self.k_t()) * w_r * i_qm
    }

    /// Mechanical (friction and windage) loss of eq. (5b) [W], >= 0.
    pub fn mechanical_loss(&self, w_r: f64) -> f64 {
        self.drag_torque(w_r) * w_r
    }

    /// Magnetic energy 3/2 * 1/2 L_s (i_dm^2 + i_qm^2) in the inductances [J].
    pub fn magnetic_energy(&self, x: Currents) -> f64 {
        0.75 * self.l_s * (x.i_dm * x.i_dm + x.i_qm * x.i_qm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pmsm() -> Pmsm {
        Pmsm {
            pole_pairs: 4.0,
            l_s: 2.05e-3,
            r_s: 0.91,
            r_i: 250.0,
            gamma: 1.0 + 0.91 / 250.0,
            lam_af: 0.0618,
            k_s: 0.0046,
            t_f: 0.026,
            c_w: 3.82e-5,
            w_th: 1.0,
            derived: Derived::default(),
        }
        .with_reciprocals()
    }

    #[test]
    fn midpoint_step_satisfies_eq_2_and_the_power_identity() {
        let m = pmsm();
        let mut x = Currents { i_dm: 0.7, i_qm: -3.1 };
        let x0 = x;
        let (v_d, v_q, w_r, k_e, h) = (12.0, -30.0, 180.0, m.back_emf_constant(-0.3), 25e-6);
        let mid = m.advance(&mut x, v_d, v_q, w_r, k_e, h);
        let w_e = 4.0 * w_r;
        // Eq. (2) at the midpoint.
        let r2a = m.gamma * m.l_s * mid.di_dm - (v_d - m.r_s * mid.i_dm + m.gamma * w_e * m.l_s * mid.i_qm);
        let r2b = m.gamma * m.l_s * mid.di_qm - (v_q - m.r_s * mid.i_qm - m.gamma * w_e * (m.l_s * mid.i_dm + k_e));
        assert!(r2a.abs() < 1e-9 && r2b.abs() < 1e-9, "{r2a} {r2b}");
        // Terminal voltage law v = R_s i + e.
        assert!((v_d - m.r_s * mid.i_d - mid.e_d).abs() < 1e-9);
        assert!((v_q - m.r_s * mid.i_q - mid.e_q).abs() < 1e-9);
        // P_bridge h = (copper + core + electromechanical) h + dE.
        let p_b = Pmsm::bridge_power(v_d, v_q, mid.i_d, mid.i_q);
        let p_em = 1.5 * 4.0 * k_e * w_r * mid.i_qm;
        let de = m.magnetic_energy(x) - m.magnetic_energy(x0);
        let res = p_b * h - (m.copper_loss(&mid) + m.core_loss(&mid) + p_em) * h - de;
        assert!(res.abs() < 1e-12 * (p_b.abs() * h).max(1e-9), "{res}");
    }

    #[test]
    fn stray_and_mechanical_losses_are_never_negative() {
        let m = pmsm();
        for &w in &[-300.0, -0.5, 0.0, 0.5, 300.0] {
            assert!(m.mechanical_loss(w) >= 0.0);
            for &i in &[-10.0, 10.0] {
                for &mode in &[0.0, 0.4, 1.0] {
                    // The mode has the sign of w T_em.
                    let mode = mode * (w * i).signum();
                    assert!(m.stray_loss(i, w, m.back_emf_constant(mode)) >= -1e-12);
                }
            }
        }
    }
}
