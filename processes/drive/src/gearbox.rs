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
}

/// The mode M of eq. (7) for a power `p` at one shaft: sgn(p) min(1, |p|/P_th).
pub fn mode(p: f64, p_th: f64) -> f64 {
    (p / p_th).clamp(-1.0, 1.0)
}

impl Gearbox {
    pub fn from_actuator(a: &Actuator) -> Gearbox {
        Gearbox { ratio: a.gear_ratio, efficiency: a.gearbox_efficiency, p_th: a.gearbox_mode_threshold_w }
    }

    /// M = sgn(w_hss T_hss) min(1, |w_hss T_hss| / P_th) (eq. 7).
    pub fn mode(&self, w_hss: f64, t_hss: f64) -> f64 {
        mode(w_hss * t_hss, self.p_th)
    }

    /// T_lss = eta_gbx^M G T_hss (eq. 6) [N m].
    pub fn link_torque(&self, w_hss: f64, t_hss: f64) -> f64 {
        self.efficiency.powf(self.mode(w_hss, t_hss)) * self.ratio * t_hss
    }

    /// Loss w_hss T_hss - w_lss T_lss >= 0 [W] (eq. 6 with w_hss = G w_lss).
    pub fn loss(&self, w_hss: f64, t_hss: f64) -> f64 {
        w_hss * t_hss - (w_hss / self.ratio) * self.link_torque(w_hss, t_hss)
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
        // |M| = |w| x / P_th < 1: solve eta^(+-|w| x / P_th) G x = T_lss_max,
        // increasing in x on [0, P_th/|w|]; bisection (once per period).
        let s = if motoring { 1.0 } else { -1.0 };
        let (mut lo, mut hi) = (0.0, self.p_th / w_hss.abs());
        for _ in 0..60 {
            let x = 0.5 * (lo + hi);
            let t = self.efficiency.powf(s * w_hss.abs() * x / self.p_th) * self.ratio * x;
            if t > t_lss_max {
                hi = x;
            } else {
                lo = x;
            }
        }
        lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: Gearbox = Gearbox { ratio: 40.0, efficiency: 0.9, p_th: 2.0 };

    #[test]
    fn eq_6_in_both_modes_and_the_blend() {
        assert!((G.link_torque(100.0, 1.0) - 36.0).abs() < 1e-12);
        assert!((G.link_torque(100.0, -1.0) + 40.0 / 0.9).abs() < 1e-12);
        assert_eq!(G.link_torque(0.0, 2.0), 80.0);
        // Inside the blend: M = 0.5.
        assert!((G.link_torque(1.0, 1.0) - 0.9f64.sqrt() * 40.0).abs() < 1e-12);
    }

    #[test]
    fn loss_is_non_negative_and_the_inverse_is_exact() {
        for &w in &[-300.0, -1.0, -0.01, 0.0, 0.01, 1.0, 300.0] {
            for &t in &[-3.0, -0.1, 0.0, 0.1, 3.0] {
                assert!(G.loss(w, t) >= -1e-12, "w {w} t {t}");
            }
            for &dir in &[-1.0, 1.0] {
                let x = G.max_hss_torque(w, dir, 89.0);
                let t = G.link_torque(w, dir * x).abs();
                assert!((t - 89.0).abs() < 1e-6, "w {w} dir {dir}: {t}");
            }
        }
    }
}
