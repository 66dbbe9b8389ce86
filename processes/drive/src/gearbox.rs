//! Epicyclic gearbox of constant efficiency (paper eqs. 6-7).
//!
//! The rotor and gearbox inertias are not here: the plant carries them,
//! reflected through G^2, on the link degree of freedom. The drive's
//! mechanical output is the link torque T_lss of eq. (6) from the motor's
//! output torque T_out of eq. (5b), with w_hss = G w_lss.

use savgs_config::actuator::Actuator;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gearbox {
    /// Gear ratio G.
    pub ratio: f64,
    /// Efficiency eta_gbx.
    pub efficiency: f64,
    /// Power threshold P_th of eq. (7) [W].
    pub p_th: f64,
    /// eta_gbx^M at M = +1 and M = -1, and ln(eta_gbx) for the M between.
    eta_motoring: f64,
    eta_generating: f64,
    ln_eta: f64,
    /// 1 / P_th and 1 / G: the substep multiplies where it would divide.
    inv_p_th: f64,
    inv_ratio: f64,
}

impl Gearbox {
    pub fn from_actuator(a: &Actuator) -> Gearbox {
        Gearbox::new(a.gear_ratio, a.gearbox_efficiency, a.gearbox_mode_threshold_w)
    }

    pub fn new(ratio: f64, efficiency: f64, p_th: f64) -> Gearbox {
        Gearbox {
            ratio,
            efficiency,
            p_th,
            eta_motoring: efficiency,
            eta_generating: 1.0 / efficiency,
            ln_eta: efficiency.ln(),
            inv_p_th: 1.0 / p_th,
            inv_ratio: 1.0 / ratio,
        }
    }

    /// eta_gbx^M.
    fn eta_pow(&self, m: f64) -> f64 {
        if m == 1.0 {
            self.eta_motoring
        } else if m == -1.0 {
            self.eta_generating
        } else if m == 0.0 {
            1.0
        } else {
            (m * self.ln_eta).exp()
        }
    }

    /// M = sgn(w_hss T_hss) min(1, |w_hss T_hss| / P_th) (eq. 7).
    pub fn mode(&self, w_hss: f64, t_hss: f64) -> f64 {
        self.power_mode(w_hss * t_hss)
    }

    /// The mode M of eq. (7) for a power `p` at one shaft: sgn(p) min(1, |p|/P_th).
    pub fn power_mode(&self, p: f64) -> f64 {
        (p * self.inv_p_th).clamp(-1.0, 1.0)
    }

    /// T_lss = eta_gbx^M G T_hss (eq. 6) [N m].
    pub fn link_torque(&self, w_hss: f64, t_hss: f64) -> f64 {
        self.eta_pow(self.mode(w_hss, t_hss)) * self.ratio * t_hss
    }

    /// Loss w_hss T_hss - w_lss T_lss >= 0 [W] (eq. 6 with w_hss = G w_lss).
    pub fn loss(&self, w_hss: f64, t_hss: f64) -> f64 {
        self.loss_at(w_hss, t_hss, self.link_torque(w_hss, t_hss))
    }

    /// [`Gearbox::loss`] with the link torque `t_lss` of (w_hss, t_hss) known.
    pub fn loss_at(&self, w_hss: f64, t_hss: f64, t_lss: f64) -> f64 {
        w_hss * t_hss - (w_hss * self.inv_ratio) * t_lss
    }

    /// The largest |T_hss| in direction `dir` (+1 or -1) whose link torque
    /// of eq. (6) stays within `t_lss_max`: the inverse used by Sat B2
    /// (eq. 22b), T_hss <= T_lss_max / (eta^M G), exact also where M blends.
    pub fn max_hss_torque(&self, w_hss: f64, dir: f64, t_lss_max: f64) -> f64 {
        let motoring = w_hss * dir > 0.0;
        let full = if motoring { t_lss_max / (self.efficiency * self.ratio) } else { t_lss_max * self.efficiency / self.ratio };
        if w_hss.abs() * full >= self.p_th || w_hss == 0.0 {
            return if w_hss == 0.0 { t_lss_max / self.ratio } else { full };
        }
        // |M| = |w| x / P_th < 1: solve eta^(+-|w| x / P_th) G x = T_lss_max
        // on [0, P_th/|w|], where it has one root: Newton on
        // ln(G x) + a x = ln(T_lss_max), a = +-|w| ln(eta) / P_th, whose
        // slope 1/x + a stays positive there (|a| x <= |ln eta|).
        let s = if motoring { 1.0 } else { -1.0 };
        let hi = self.p_th / w_hss.abs();
        let a = s * w_hss.abs() * self.ln_eta / self.p_th;
        let target = t_lss_max.ln();
        let mut x = (t_lss_max / self.ratio).min(hi);
        for _ in 0..20 {
            let r = (self.ratio * x).ln() + a * x - target;
            let dx = r / (1.0 / x + a);
            x = (x - dx).clamp(0.5 * x, hi);
            if dx.abs() <= 1e-15 * x {
                break;
            }
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g() -> Gearbox {
        Gearbox::new(40.0, 0.9, 2.0)
    }

    #[test]
    fn eq_6_in_both_modes_and_the_blend() {
        let g = g();
        assert!((g.link_torque(100.0, 1.0) - 36.0).abs() < 1e-12);
        assert!((g.link_torque(100.0, -1.0) + 40.0 / 0.9).abs() < 1e-12);
        assert_eq!(g.link_torque(0.0, 2.0), 80.0);
        // Inside the blend: M = 0.5.
        assert!((g.link_torque(1.0, 1.0) - 0.9f64.sqrt() * 40.0).abs() < 1e-12);
    }

    #[test]
    fn loss_is_non_negative_and_the_inverse_is_exact() {
        let g = g();
        for &w in &[-300.0, -1.0, -0.01, 0.0, 0.01, 1.0, 300.0] {
            for &t in &[-3.0, -0.1, 0.0, 0.1, 3.0] {
                assert!(g.loss(w, t) >= -1e-12, "w {w} t {t}");
            }
            for &dir in &[-1.0, 1.0] {
                let x = g.max_hss_torque(w, dir, 89.0);
                let t = g.link_torque(w, dir * x).abs();
                assert!((t - 89.0).abs() < 1e-6, "w {w} dir {dir}: {t}");
            }
        }
    }
}
