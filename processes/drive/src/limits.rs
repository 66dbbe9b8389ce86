//! The limits of paper Fig. 11 on the q-axis current reference: Sat B1
//! (eq. 22a), Sat B2 (eq. 22b), their continuous-to-peak blend with the
//! longitudinal acceleration, and the speed-limit feedback g(M, w) (eq. 23).

use crate::gearbox::Gearbox;
use crate::pmsm::Pmsm;
use savgs_config::actuator::{Actuator, GeneratingLimitMode};
use savgs_config::maneuver::ActuatorEnvelope;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub i_cont: f64,
    pub i_peak: f64,
    pub t_cont: f64,
    pub t_peak: f64,
    pub blend_start: f64,
    pub blend_mid: f64,
    pub blend_k: f64,
    pub blend_full: f64,
    /// Guard band of Sat B2 as a fraction of T_lss_max.
    pub t_guard: f64,
    /// w_m_max, w_g_max of eq. (23a), high-speed shaft [rad/s].
    pub w_m_max: f64,
    pub w_g_max: f64,
    /// K_w of eq. (23b), the paper's continuous-time gain [A s/rad].
    pub k_w: f64,
    /// The gain applied once per actuator period, motoring and generating
    /// (see [`Limits::discretise`]) [A s/rad].
    pub k_w_mot: f64,
    pub k_w_gen: f64,
    /// When w_g_max applies (eq. 23a).
    pub generating_mode: GeneratingLimitMode,
}

/// The limits in effect for one period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// I_max of eq. (22a) [A].
    pub i_max: f64,
    /// T_lss_max of eq. (22b) [N m].
    pub t_lss_max: f64,
}

/// Bounds on i_qm* [A] and which limit sets each bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentBounds {
    pub lo: f64,
    pub hi: f64,
    /// true where Sat B2 (torque) is tighter than Sat B1 (current).
    pub lo_is_torque: bool,
    pub hi_is_torque: bool,
}

impl CurrentBounds {
    pub fn clamp(&self, i: f64) -> f64 {
        i.clamp(self.lo, self.hi)
    }
}

impl Limits {
    pub fn from_actuator(a: &Actuator) -> Limits {
        Limits {
            i_cont: a.current_continuous_a,
            i_peak: a.current_peak_a,
            t_cont: a.link_torque_continuous_nm,
            t_peak: a.link_torque_peak_nm,
            blend_start: a.limit_blend_start_mps2,
            blend_mid: a.limit_blend_mid_mps2,
            blend_k: a.limit_blend_steepness_s2_per_m,
            blend_full: a.limit_blend_full_mps2,
            t_guard: a.link_torque_guard_band_percent / 100.0,
            w_m_max: a.motoring_speed_limit_rad_s,
            w_g_max: a.generating_speed_limit_rad_s,
            k_w: a.speed_feedback_gain_a_s_per_rad,
            k_w_mot: a.speed_feedback_gain_a_s_per_rad,
            k_w_gen: a.speed_feedback_gain_a_s_per_rad,
            generating_mode: a.generating_limit_mode,
        }
    }

    /// The speed feedback (23b) closes through the plant once per actuator
    /// period `dt`. With the rotor inertia reflected on the link
    /// (`j_link_eff`), the continuous loop J dw/dt = -c dw has the decay rate
    /// c/J = K_w G k_lss / J per rad/s of rotor overspeed (k_lss: link torque
    /// per ampere of i_qm, eta G 3/2 n_pp K_t motoring, G/eta 3/2 n_pp K_t
    /// generating). For the Table II actuator x = c dt / J is about 5 at
    /// 1 kHz: the sampled proportional loop would diverge (or chatter at the
    /// current limits). The drive applies the pole-matched discrete
    /// equivalent K_w (1 - e^(-x)) / x, which decays like the continuous loop
    /// over one period.
    pub fn discretise(&mut self, dt: f64, j_link_eff: f64, ratio: f64, k_lss_mot: f64, k_lss_gen: f64) {
        let eff = |k_lss: f64| {
            let x = self.k_w * ratio * k_lss * dt / j_link_eff;
            if x > 1e-12 {
                self.k_w * (1.0 - (-x).exp()) / x
            } else {
                self.k_w
            }
        };
        self.k_w_mot = eff(k_lss_mot);
        self.k_w_gen = eff(k_lss_gen);
    }

    /// Fraction s in [0, 1] of the way from continuous to peak limits, an
    /// arctangent in |a_x| like eq. (21a), normalised so that s(0) = 0 and
    /// s = 1 from |a_x| = a_full:
    /// s = (atan(k(|a_x| - a_mid)) - atan(-k a_mid)) / (atan(k(a_full - a_mid)) - atan(-k a_mid)).
    pub fn blend(&self, ax_mps2: f64) -> f64 {
        let a = ax_mps2.abs();
        if !a.is_finite() {
            return 0.0;
        }
        let f = |x: f64| (self.blend_k * (x - self.blend_mid)).atan();
        if a <= self.blend_start {
            return 0.0;
        }
        ((f(a) - f(self.blend_start)) / (f(self.blend_full) - f(self.blend_start))).clamp(0.0, 1.0)
    }

    /// I_max and T_lss_max for the period (eq. 22): held at continuous for
    /// `Continuous`, blended by |a_x| for `AccelerationBlend`.
    pub fn envelope(&self, kind: ActuatorEnvelope, ax_mps2: f64) -> Envelope {
        let s = match kind {
            ActuatorEnvelope::Continuous => 0.0,
            ActuatorEnvelope::AccelerationBlend => self.blend(ax_mps2),
        };
        Envelope { i_max: self.i_cont + s * (self.i_peak - self.i_cont), t_lss_max: self.t_cont + s * (self.t_peak - self.t_cont) }
    }

    /// The envelope Sat B2 aims at (eq. 22b): T_lss_max less the guard
    /// band, so that the period-mean torque, current transients included,
    /// stays within the rated T_lss_max. I_max is unchanged.
    pub fn guarded(&self, env: Envelope) -> Envelope {
        Envelope { i_max: env.i_max, t_lss_max: env.t_lss_max * (1.0 - self.t_guard) }
    }

    /// Whether the generating limit w_g_max bounds the speed this period
    /// (eq. 23a): the commanded torque generates, or, in
    /// `OverhaulingLoad` mode, the load torque on the link (`load_nm`)
    /// drives it the way it turns (`w_link`), so that holding the speed
    /// takes generating.
    pub fn generating_limit(&self, w_link: f64, commanded_generating: bool, load_nm: f64) -> bool {
        match self.generating_mode {
            GeneratingLimitMode::CommandedTorque => commanded_generating,
            GeneratingLimitMode::OverhaulingLoad => commanded_generating || w_link * load_nm > 0.0,
        }
    }

    /// g(M, w) = sgn(w_hss) [max(|w_hss|, w_hss_max) - w_hss_max] K_w
    /// (eq. 23b) [A], with w_hss_max = w_m_max motoring and w_g_max
    /// generating (eq. 23a); `generating` from [`Limits::generating_limit`].
    /// The gain is the per-period one of [`Limits::discretise`].
    pub fn speed_feedback(&self, w_hss: f64, generating: bool) -> f64 {
        let (w_max, k_w) = if generating { (self.w_g_max, self.k_w_gen) } else { (self.w_m_max, self.k_w_mot) };
        w_hss.signum() * (w_hss.abs().max(w_max) - w_max) * k_w
    }
}

/// Sat B1 (eq. 22a) as bounds on i_qm*: the steady-state terminal currents
/// with i_dm = 0 are i_d = -alpha i_qm, i_q = i_qm + beta (alpha = w_e L_s / R_i,
/// beta = w_e K_e / R_i, eq. 3), so sqrt(i_d^2 + i_q^2) <= I_max is the
/// quadratic (1 + alpha^2) i^2 + 2 beta i + beta^2 - I_max^2 <= 0.
pub fn current_bounds(pmsm: &Pmsm, w_r: f64, i_max: f64) -> (f64, f64) {
    let w_e = pmsm.pole_pairs * w_r;
    let alpha = w_e * pmsm.l_s / pmsm.r_i;
    // Positive i_qm motors when w_r >= 0 (K_e = lam_af), negative regenerates.
    let root = |k_e: f64, upper: bool| {
        let beta = w_e * k_e / pmsm.r_i;
        let a = 1.0 + alpha * alpha;
        let disc = i_max * i_max * a - alpha * alpha * beta * beta;
        if disc <= 0.0 {
            return 0.0;
        }
        let r = if upper { (-beta + disc.sqrt()) / a } else { (-beta - disc.sqrt()) / a };
        if upper {
            r.max(0.0)
        } else {
            r.min(0.0)
        }
    };
    let (k_mot, k_gen) = (pmsm.back_emf_constant(1.0), pmsm.back_emf_constant(-1.0));
    let (k_hi, k_lo) = if w_r >= 0.0 { (k_mot, k_gen) } else { (k_gen, k_mot) };
    (root(k_lo, false), root(k_hi, true))
}

/// Sat B2 (eq. 22b) as bounds on i_qm*: |T_lss| <= T_lss_max with T_hss =
/// T_out = T_em - T_drag (eq. 5b) and T_em = 3/2 n_pp K_t i_qm (eq. 5a).
pub fn torque_bounds(pmsm: &Pmsm, gbx: &Gearbox, w_r: f64, t_lss_max: f64) -> (f64, f64) {
    let drag = pmsm.drag_torque(w_r);
    let kt = pmsm.torque_per_amp();
    let hi = (gbx.max_hss_torque(w_r, 1.0, t_lss_max) + drag) / kt;
    let lo = (-gbx.max_hss_torque(w_r, -1.0, t_lss_max) + drag) / kt;
    (lo.min(0.0), hi.max(0.0))
}

/// The intersection of Sat B1 and Sat B2 over the rotor speeds at the start
/// and end of the period (the speed is extrapolated linearly between them).
pub fn bounds(pmsm: &Pmsm, gbx: &Gearbox, env: Envelope, w_r0: f64, w_r1: f64) -> CurrentBounds {
    let (c_lo0, c_hi0) = current_bounds(pmsm, w_r0, env.i_max);
    let (c_lo1, c_hi1) = current_bounds(pmsm, w_r1, env.i_max);
    let (t_lo0, t_hi0) = torque_bounds(pmsm, gbx, w_r0, env.t_lss_max);
    let (t_lo1, t_hi1) = torque_bounds(pmsm, gbx, w_r1, env.t_lss_max);
    let (c_lo, c_hi) = (c_lo0.max(c_lo1), c_hi0.min(c_hi1));
    let (t_lo, t_hi) = (t_lo0.max(t_lo1), t_hi0.min(t_hi1));
    CurrentBounds { lo: c_lo.max(t_lo), hi: c_hi.min(t_hi), lo_is_torque: t_lo > c_lo, hi_is_torque: t_hi < c_hi }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> Limits {
        Limits {
            i_cont: 8.2,
            i_peak: 24.0,
            t_cont: 89.0,
            t_peak: 205.0,
            blend_start: 0.0,
            blend_mid: 7.0,
            blend_k: 1.5,
            blend_full: 9.0,
            t_guard: 0.005,
            w_m_max: 628.3,
            w_g_max: 200.0,
            k_w: 2.0,
            k_w_mot: 2.0,
            k_w_gen: 2.0,
            generating_mode: GeneratingLimitMode::OverhaulingLoad,
        }
    }

    #[test]
    fn generating_limit_follows_the_commanded_torque_or_an_overhauling_load() {
        let mut l = limits();
        // The commanded torque generates: w_g_max in both modes.
        assert!(l.generating_limit(5.0, true, -10.0));
        // Motoring against the load (it opposes the motion): w_m_max.
        assert!(!l.generating_limit(5.0, false, -10.0));
        assert!(!l.generating_limit(-5.0, false, 10.0));
        // Motoring with an overhauling load (it pushes the way the link
        // turns): w_g_max, so that the drive can still brake it there.
        assert!(l.generating_limit(5.0, false, 10.0));
        assert!(l.generating_limit(-5.0, false, -10.0));
        l.generating_mode = GeneratingLimitMode::CommandedTorque;
        assert!(!l.generating_limit(5.0, false, 10.0));
        assert!(l.generating_limit(5.0, true, 10.0));
    }

    #[test]
    fn blend_is_continuous_at_rest_near_continuous_when_accelerating_and_peak_when_braking_hard() {
        let l = limits();
        assert_eq!(l.blend(0.0), 0.0);
        assert!(l.blend(4.3) < 0.1, "{}", l.blend(4.3));
        assert!(l.blend(-4.3) == l.blend(4.3));
        assert_eq!(l.blend(-1.1 * 9.80665), 1.0);
        assert_eq!(l.envelope(ActuatorEnvelope::Continuous, -11.0).t_lss_max, 89.0);
        assert_eq!(l.envelope(ActuatorEnvelope::AccelerationBlend, -11.0).t_lss_max, 205.0);
        let mut last = 0.0;
        for k in 0..200 {
            let s = l.blend(k as f64 * 0.05);
            assert!(s >= last);
            last = s;
        }
    }

    #[test]
    fn guard_band_lowers_only_the_torque_bound() {
        let l = limits();
        let env = l.envelope(ActuatorEnvelope::Continuous, 0.0);
        let g = l.guarded(env);
        assert_eq!(g.i_max, env.i_max);
        assert!((g.t_lss_max - 89.0 * 0.995).abs() < 1e-12);
    }

    #[test]
    fn speed_feedback_eq_23() {
        let l = limits();
        assert_eq!(l.speed_feedback(150.0, true), 0.0);
        assert!((l.speed_feedback(210.0, true) - 20.0).abs() < 1e-12);
        assert!((l.speed_feedback(-210.0, true) + 20.0).abs() < 1e-12);
        assert_eq!(l.speed_feedback(210.0, false), 0.0);
    }

    #[test]
    fn discretised_gain_matches_the_continuous_decay_over_one_period() {
        let mut l = limits();
        let (dt, j, g, k_gen) = (1e-3, 0.224, 40.0, 0.3432 * 40.0 / 0.9);
        l.discretise(dt, j, g, 0.3432 * 40.0 * 0.9, k_gen);
        let x = l.k_w * g * k_gen * dt / j;
        assert!(x > 2.0, "the undiscretised loop would be unstable: x = {x}");
        let factor = 1.0 - l.k_w_gen * g * k_gen * dt / j;
        assert!((factor - (-x).exp()).abs() < 1e-12);
        assert!(l.k_w_mot > l.k_w_gen && l.k_w_mot < l.k_w);
    }
}
