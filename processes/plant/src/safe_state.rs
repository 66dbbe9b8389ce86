//! The safe state of an unpowered drive: what brakes the link while its
//! drive is dead, hung or switched off (docs/safe-state.md derives the
//! preset's choice).
//!
//! The drive's hardware connects the motor's phases to a passive circuit
//! (`actuator.toml` `safe_state`): nothing (open phases), a short circuit,
//! or a star of braking resistors R_e. The link back-drives the rotor; the
//! magnet's back-emf drives a current through the circuit, and that current
//! brakes the rotor. With the dq model of the drive (paper eqs. 2-5, iron
//! loss R_i across the magnetizing branch, L_d = L_q = L_s) and the terminal
//! voltage v = -R_e i, the steady state at electrical speed w_e is
//!
//!   e = -(R_s + R_e) i,  i_m = i - e / R_i = -e / R_p,  1/R_p = 1/(R_s + R_e) + 1/R_i,
//!   i_qm = -w_e K R_p / (R_p^2 + (w_e L_s)^2),  i_dm = (w_e L_s / R_p) i_qm,
//!   T_em = 3/2 n_pp K i_qm = -3/2 n_pp K^2 w_e R_p / (R_p^2 + (w_e L_s)^2)   (eq. 5a)
//!
//! with K = K_t = lam_af - K_s (a generator: K_e = K_t, eq. 5). Open phases
//! are R_e -> infinity, R_p = R_i: the iron loss still brakes. The
//! currents settle with the electrical time constant L_s / R_p (2.3 ms
//! short-circuited, 0.15 ms with the preset's resistor), short against
//! the link's motion (its natural period about 0 is ~0.25 s), so the
//! plant uses this steady state at each instant (quasi-statically) rather
//! than two more states per corner. Friction and windage (eq. 5b) add to
//! T_em at the rotor; the gearbox, back-driven, needs G / eta_gbx of the
//! rotor's braking torque at the link. All of that power is heat.

use crate::geometry::CornerGeometry;
use crate::multibody::Model;
use savgs_config::actuator::{Actuator, SafeState};

/// One unpowered actuator's braking, seen at the link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafeCircuit {
    pub pole_pairs: f64,
    /// K = lam_af - K_s [V s/rad].
    pub k: f64,
    pub l_s: f64,
    pub r_s: f64,
    pub r_i: f64,
    /// External resistance per phase [ohm]; None for open phases.
    pub r_ext: Option<f64>,
    pub gear_ratio: f64,
    pub gearbox_efficiency: f64,
    pub friction_nm: f64,
    pub windage_nm_s_per_rad: f64,
    pub smoothing_rad_s: f64,
}

impl SafeCircuit {
    /// The preset's safe state.
    pub fn from_actuator(a: &Actuator) -> SafeCircuit {
        let r_ext = match a.safe_state {
            SafeState::OpenPhases => None,
            SafeState::ShortCircuit => Some(0.0),
            SafeState::BrakingResistor => Some(a.braking_resistance_ohm),
        };
        SafeCircuit {
            pole_pairs: a.pole_pairs as f64,
            k: a.magnet_flux_v_s_per_rad - a.stray_loss_v_s_per_rad,
            l_s: a.stator_inductance_h,
            r_s: a.stator_resistance_ohm,
            r_i: a.iron_loss_resistance_ohm,
            r_ext,
            gear_ratio: a.gear_ratio,
            gearbox_efficiency: a.gearbox_efficiency,
            friction_nm: a.friction_torque_nm,
            windage_nm_s_per_rad: a.windage_nm_s_per_rad,
            smoothing_rad_s: a.friction_smoothing_rad_s,
        }
    }

    /// The same actuator with another external resistance (None: open).
    pub fn with_resistance(&self, r_ext: Option<f64>) -> SafeCircuit {
        SafeCircuit { r_ext, ..*self }
    }

    /// R_p: (R_s + R_e) in parallel with R_i [ohm].
    pub fn parallel_resistance(&self) -> f64 {
        match self.r_ext {
            None => self.r_i,
            Some(r) => 1.0 / (1.0 / (self.r_s + r) + 1.0 / self.r_i),
        }
    }

    /// Electrical time constant L_s / R_p [s].
    pub fn time_constant_s(&self) -> f64 {
        self.l_s / self.parallel_resistance()
    }

    /// Steady-state magnetizing currents (i_dm, i_qm) at rotor speed `w_r` [A].
    pub fn currents(&self, w_r: f64) -> (f64, f64) {
        let w_e = self.pole_pairs * w_r;
        let r_p = self.parallel_resistance();
        let x = w_e * self.l_s;
        let i_qm = -w_e * self.k * r_p / (r_p * r_p + x * x);
        (x / r_p * i_qm, i_qm)
    }

    /// Electromagnetic torque at the rotor, eq. (5a) with the steady-state
    /// currents [N m] (opposes `w_r`).
    pub fn em_torque_rotor(&self, w_r: f64) -> f64 {
        1.5 * self.pole_pairs * self.k * self.currents(w_r).1
    }

    /// Torque of the unpowered actuator on the link at link speed `w` [N m]:
    /// electrical braking, friction and windage (eq. 5b, sgn smoothed as in
    /// the drive) at the rotor, times G / eta_gbx. Always opposes `w`; its
    /// power `torque * w` is the heat of the safe state.
    pub fn link_torque(&self, w: f64) -> f64 {
        let w_r = self.gear_ratio * w;
        let s = (w_r / self.smoothing_rad_s).clamp(-1.0, 1.0);
        let drag = s * (self.friction_nm + self.windage_nm_s_per_rad * w_r.abs());
        self.gear_ratio / self.gearbox_efficiency * (self.em_torque_rotor(w_r) - drag)
    }

    /// Viscous damping at the link for slow motion (w_e L_s << R_p),
    /// windage included, friction not [N m s/rad]:
    /// c = G^2 / eta (3/2 n_pp^2 K^2 / R_p + c_w).
    pub fn damping_nm_s_per_rad(&self) -> f64 {
        let c_r = 1.5 * self.pole_pairs * self.pole_pairs * self.k * self.k / self.parallel_resistance() + self.windage_nm_s_per_rad;
        self.gear_ratio * self.gear_ratio / self.gearbox_efficiency * c_r
    }

    /// The external resistance that gives slow-motion damping `c` at the
    /// link [ohm] (None: `c` is out of reach, below the open phases' or
    /// above the short circuit's).
    pub fn resistance_for_damping(&self, c: f64) -> Option<f64> {
        let g2 = self.gear_ratio * self.gear_ratio / self.gearbox_efficiency;
        let a = 1.5 * self.pole_pairs * self.pole_pairs * self.k * self.k;
        let g_p = (c / g2 - self.windage_nm_s_per_rad) / a;
        let g_series = g_p - 1.0 / self.r_i;
        if g_series <= 0.0 {
            return None;
        }
        let r = 1.0 / g_series - self.r_s;
        (r >= 0.0).then_some(r)
    }
}

/// The link alone about its pivot, the rest of the corner quasi-static: the
/// wishbone held at `th_lw`, the strut's force changing with its length at
/// `series_stiffness` (the spring in series with the tire, reflected to the
/// strut axis), the strut's damper acting on the link's share of its speed.
/// The design model of docs/safe-state.md.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkAlone {
    pub geo: CornerGeometry,
    pub th_lw: f64,
    /// Strut force at link rotation 0, compression positive [N].
    pub strut_force_at_zero_n: f64,
    pub series_stiffness_n_per_m: f64,
    pub damper_ns_per_m: f64,
    /// J_eff: link, gearbox and rotor, reflected to the link [kg m^2].
    pub inertia_kg_m2: f64,
}

/// A computed return of the link.
#[derive(Debug, Clone, PartialEq)]
pub struct Return {
    /// Link rotation every `dt_s` from the loss [rad].
    pub angle_rad: Vec<f64>,
    pub dt_s: f64,
}

impl Return {
    /// The most negative rotation [rad].
    pub fn min_rad(&self) -> f64 {
        self.angle_rad.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Time from the start until the rotation stays within `band` of
    /// `centre` [s] (None: not within the span computed).
    pub fn settle_s(&self, centre: f64, band: f64) -> Option<f64> {
        settle_time(&self.angle_rad, self.dt_s, centre, band)
    }
}

/// Time from sample 0 until `x` stays within `band` of `centre` (the first
/// sample after the last one outside) [s]; None if the last sample is
/// outside.
pub fn settle_time(x: &[f64], dt: f64, centre: f64, band: f64) -> Option<f64> {
    match x.iter().rposition(|v| (v - centre).abs() > band) {
        None => Some(0.0),
        Some(i) if i + 1 < x.len() => Some((i + 1) as f64 * dt),
        Some(_) => None,
    }
}

impl LinkAlone {
    /// Link rotation theta -> strut length [m].
    fn length(&self, theta: f64) -> f64 {
        self.geo.strut_length(self.th_lw, self.geo.th_sl_se + theta)
    }

    /// The strut's torque on the link at rest at rotation `theta` (eq. 19)
    /// [N m], positive increasing theta.
    pub fn restoring_torque(&self, theta: f64) -> f64 {
        let th_sl = self.geo.th_sl_se + theta;
        let f = self.strut_force_at_zero_n + self.series_stiffness_n_per_m * (self.length(0.0) - self.length(theta));
        self.geo.link_torque(f, self.th_lw, th_sl)
    }

    /// Where the strut's torque vanishes near rotation 0 (the link aligned
    /// with the strut at this wishbone angle, eq. 16) [rad].
    pub fn equilibrium_rad(&self) -> f64 {
        let d = self.geo.th_sl_static(self.th_lw) - self.geo.th_sl_se;
        (d + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
    }

    /// Restoring stiffness -dT/dtheta at the equilibrium [N m/rad].
    pub fn stiffness_nm_per_rad(&self) -> f64 {
        let (e, h) = (self.equilibrium_rad(), 1e-5);
        -(self.restoring_torque(e + h) - self.restoring_torque(e - h)) / (2.0 * h)
    }

    /// Critical damping 2 sqrt(K J) of the linearised link [N m s/rad].
    pub fn critical_damping_nm_s_per_rad(&self) -> f64 {
        2.0 * (self.stiffness_nm_per_rad() * self.inertia_kg_m2).sqrt()
    }

    /// Undamped natural frequency sqrt(K / J) [rad/s].
    pub fn natural_frequency_rad_s(&self) -> f64 {
        (self.stiffness_nm_per_rad() / self.inertia_kg_m2).sqrt()
    }

    /// The link released at rest at `theta0` with the safe state `circuit`
    /// (RK4 at `dt` for `t_end`).
    pub fn release(&self, circuit: &SafeCircuit, theta0: f64, dt: f64, t_end: f64) -> Return {
        let f = |th: f64, w: f64| {
            let dl = self.geo.dl_dth_sl(self.th_lw, self.geo.th_sl_se + th);
            let damper = -self.damper_ns_per_m * dl * dl * w;
            (self.restoring_torque(th) + damper + circuit.link_torque(w)) / self.inertia_kg_m2
        };
        let n = (t_end / dt).round() as usize;
        let (mut th, mut w) = (theta0, 0.0);
        let mut angle_rad = Vec::with_capacity(n + 1);
        angle_rad.push(th);
        for _ in 0..n {
            let k1 = (w, f(th, w));
            let k2 = (w + 0.5 * dt * k1.1, f(th + 0.5 * dt * k1.0, w + 0.5 * dt * k1.1));
            let k3 = (w + 0.5 * dt * k2.1, f(th + 0.5 * dt * k2.0, w + 0.5 * dt * k2.1));
            let k4 = (w + dt * k3.1, f(th + dt * k3.0, w + dt * k3.1));
            th += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            w += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            angle_rad.push(th);
        }
        Return { angle_rad, dt_s: dt }
    }
}

impl LinkAlone {
    /// Corner `c` of `model` with the wishbone at `th_lw` and the strut at
    /// force `strut_force_n` (a state of a run, e.g. the moment a drive is
    /// lost), the force held over the return (`series_stiffness` 0): the
    /// corner's load is the car's statics' (weight, load transfer), and the
    /// body follows the corner's new height over its own heave period
    /// rather than compressing the spring. [`LinkAlone::held_body_stiffness`]
    /// gives the other bound.
    pub fn from_model(model: &Model, c: usize, th_lw: f64, strut_force_n: f64) -> LinkAlone {
        let cp = &model.corners[c];
        LinkAlone {
            geo: cp.geo.clone(),
            th_lw,
            strut_force_at_zero_n: strut_force_n,
            series_stiffness_n_per_m: 0.0,
            damper_ns_per_m: cp.damper_c,
            inertia_kg_m2: model.link_inertia,
        }
    }

    /// Corner `c` of `model` at its design static equilibrium.
    pub fn at_static_equilibrium(model: &Model, c: usize) -> LinkAlone {
        let cp = &model.corners[c];
        let (th_lw, th_sl) = (cp.geo.th_lw_se, cp.geo.th_sl_se);
        let f = cp.spring_k * (cp.strut_free_length - cp.geo.strut_length(th_lw, th_sl));
        LinkAlone::from_model(model, c, th_lw, f)
    }

    /// The stiff bound of the strut force's change with the link: the body
    /// held, the strut spring in series with the tire's radial rate seen
    /// along the strut, k_tire / IR^2 [N/m].
    pub fn held_body_stiffness(model: &Model, c: usize, th_lw: f64) -> f64 {
        let cp = &model.corners[c];
        let (_, dh, _) = cp.geo.hub_derivatives(th_lw);
        let ir = -cp.geo.dl_dth_lw(th_lw, cp.geo.th_sl_se) / dh[1];
        let k_w = model.tire_k / (ir * ir);
        cp.spring_k * k_w / (cp.spring_k + k_w)
    }

    /// The same link with the strut force changing at `k` [N/m] from
    /// `strut_force_n` at rotation `theta`.
    pub fn with_series_stiffness(&self, k: f64, strut_force_n: f64, theta: f64) -> LinkAlone {
        let mut l = LinkAlone { series_stiffness_n_per_m: k, ..self.clone() };
        l.strut_force_at_zero_n = strut_force_n - k * (l.length(0.0) - l.length(theta));
        l
    }
}

/// The settling band of the reversion: within 5 deg of rotation 0.
pub const SETTLE_BAND_RAD: f64 = 5.0 * std::f64::consts::PI / 180.0;
/// Step and span of the design model's integration [s].
pub const DESIGN_DT_S: f64 = 1e-4;
pub const DESIGN_SPAN_S: f64 = 3.0;

/// Predicted time from the loss until the link stays within 5 deg of 0,
/// released at rest from `theta0` with `circuit` [s] (None: not within
/// the design span).
pub fn predicted_settle_s(link: &LinkAlone, circuit: &SafeCircuit, theta0: f64) -> Option<f64> {
    link.release(circuit, theta0, DESIGN_DT_S, DESIGN_SPAN_S).settle_s(0.0, SETTLE_BAND_RAD)
}

/// One candidate of the design search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    pub resistance_ohm: f64,
    /// Most negative excursion past the equilibrium [rad] (0: none).
    pub overshoot_rad: f64,
    pub settle_s: Option<f64>,
}

/// The return from `theta0` for each external resistance in `resistances`.
pub fn sweep(link: &LinkAlone, circuit: &SafeCircuit, theta0: f64, resistances: &[f64]) -> Vec<Candidate> {
    let e = link.equilibrium_rad();
    resistances
        .iter()
        .map(|&r| {
            let ret = link.release(&circuit.with_resistance(Some(r)), theta0, DESIGN_DT_S, DESIGN_SPAN_S);
            Candidate { resistance_ohm: r, overshoot_rad: (e - ret.min_rad()).max(0.0), settle_s: ret.settle_s(0.0, SETTLE_BAND_RAD) }
        })
        .collect()
}

/// The largest external resistance (least damping, fastest) of a 0.1 ohm
/// grid from 0 up to `r_max` below which no resistance lets the link,
/// released from `theta0`, swing past its equilibrium (by 0.01 deg).
pub fn largest_resistance_without_overshoot(link: &LinkAlone, circuit: &SafeCircuit, theta0: f64, r_max: f64) -> Option<f64> {
    (0..=(r_max * 10.0).round() as usize)
        .map(|i| i as f64 * 0.1)
        .take_while(|&r| sweep(link, circuit, theta0, &[r])[0].overshoot_rad < 0.01f64.to_radians())
        .last()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circuit(r_ext: Option<f64>) -> SafeCircuit {
        // The preset's PMSM (Table II).
        SafeCircuit {
            pole_pairs: 4.0,
            k: 0.0618 - 0.0046,
            l_s: 2.05e-3,
            r_s: 0.91,
            r_i: 250.0,
            r_ext,
            gear_ratio: 40.0,
            gearbox_efficiency: 0.9,
            friction_nm: 0.026,
            windage_nm_s_per_rad: 3.82e-5,
            smoothing_rad_s: 1.0,
        }
    }

    /// The steady currents satisfy eqs. (2)-(3) with v = -R_e i, and the
    /// shaft power equals the heat in R_s, R_e and R_i.
    #[test]
    fn steady_currents_solve_the_circuit_and_balance_the_power() {
        for r_ext in [None, Some(0.0), Some(12.0)] {
            let c = circuit(r_ext);
            for w_r in [-500.0, -20.0, 3.0, 150.0, 600.0] {
                let (i_dm, i_qm) = c.currents(w_r);
                let w_e = c.pole_pairs * w_r;
                let (e_d, e_q) = (-w_e * c.l_s * i_qm, w_e * (c.l_s * i_dm + c.k));
                let (i_d, i_q) = (i_dm + e_d / c.r_i, i_qm + e_q / c.r_i);
                let (v_d, v_q) = (c.r_s * i_d + e_d, c.r_s * i_q + e_q);
                let scale = c.k * w_e.abs();
                match r_ext {
                    None => assert!(i_d.abs() < 1e-12 * scale && i_q.abs() < 1e-12 * scale, "open: i = ({i_d}, {i_q})"),
                    Some(r) => assert!((v_d + r * i_d).abs() < 1e-12 * scale && (v_q + r * i_q).abs() < 1e-12 * scale),
                }
                let heat = 1.5 * (c.r_s + r_ext.unwrap_or(0.0)) * (i_d * i_d + i_q * i_q) + 1.5 * (e_d * e_d + e_q * e_q) / c.r_i;
                let shaft = -c.em_torque_rotor(w_r) * w_r;
                assert!((shaft - heat).abs() < 1e-9 * heat.max(1e-9), "w_r {w_r}: shaft {shaft} W, heat {heat} W");
                assert!(shaft > 0.0);
            }
        }
    }

    /// The short circuit's torque peaks where w_e L_s = R_p and falls beyond.
    #[test]
    fn short_circuit_torque_peaks_at_the_corner_speed() {
        let c = circuit(Some(0.0));
        let w_peak = c.parallel_resistance() / (c.l_s * c.pole_pairs);
        let t = |w: f64| -c.em_torque_rotor(w);
        assert!(t(w_peak) > t(0.9 * w_peak) && t(w_peak) > t(1.1 * w_peak));
        let t_max = 0.75 * c.pole_pairs * c.k * c.k / c.l_s;
        assert!((t(w_peak) - t_max).abs() < 1e-12 * t_max);
    }

    /// The slow-motion damping is the slope of the link torque, and the
    /// resistance for a damping inverts it.
    #[test]
    fn damping_is_the_slope_and_inverts() {
        for r in [0.0, 5.0, 12.0, 40.0] {
            let c = circuit(Some(r));
            // Beyond the friction's smoothing band, the friction is constant.
            let (w1, w2) = (0.03, 0.035);
            let slope = -(c.link_torque(w2) - c.link_torque(w1)) / (w2 - w1);
            let d = c.damping_nm_s_per_rad();
            assert!((slope - d).abs() < 1e-3 * d, "R_e {r}: slope {slope}, damping {d}");
            let back = c.resistance_for_damping(d).unwrap();
            assert!((back - r).abs() < 1e-9 * (1.0 + r), "{back} vs {r}");
        }
        let open = circuit(None).damping_nm_s_per_rad();
        assert!(circuit(None).resistance_for_damping(0.5 * open).is_none());
        assert!(circuit(None).resistance_for_damping(2.0 * circuit(Some(0.0)).damping_nm_s_per_rad()).is_none());
    }

    #[test]
    fn settle_time_is_after_the_last_sample_outside() {
        assert_eq!(settle_time(&[3.0, 2.0, 0.5, -0.2, 0.1], 0.1, 0.0, 1.0), Some(0.2));
        assert_eq!(settle_time(&[0.5, 0.1], 0.1, 0.0, 1.0), Some(0.0));
        assert_eq!(settle_time(&[0.5, 2.0], 0.1, 0.0, 1.0), None);
        assert_eq!(settle_time(&[3.0, 0.5, 1.5, 0.1], 0.1, 0.0, 1.0), Some(0.30000000000000004));
    }
}
