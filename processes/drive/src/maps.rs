//! Steady-state actuator maps (paper Fig. 9): torque-speed envelopes at
//! the link as limited by the PMSM and by the gearbox, the overall
//! efficiency on a grid, the highest steady no-load speeds at 70, 160 and
//! 320 V, and the rated point at 160 V. Pure data; plotting lives elsewhere.
//!
//! Steady state with zero d-axis control (i_dm = 0) in the motoring
//! quadrant (T_lss >= 0, w_lss >= 0). The envelopes are the hardware's:
//! current (22a), bridge voltage V_DC/sqrt(3) with eta_bridge, the gearbox
//! torque (22b) and the motoring speed limit (23a); the 500 W soft limit of
//! (25) and the generating speed limit are control choices and not drawn.

use crate::bridge::Bridge;
use crate::gearbox::Gearbox;
use crate::limits::current_bounds;
use crate::pmsm::Pmsm;
use savgs_config::Preset;

/// The bus voltages whose steady no-load speeds Fig. 9 marks [V].
pub const MAP_BUS_VOLTAGES_V: [f64; 3] = [70.0, 160.0, 320.0];
/// Points per envelope curve.
const ENVELOPE_POINTS: usize = 101;

/// One point of a torque-speed curve at the link (low-speed shaft).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueSpeedPoint {
    pub link_speed_rad_s: f64,
    pub link_torque_nm: f64,
}

/// Overall efficiency P_link / P_DC on a regular grid.
#[derive(Debug, Clone, PartialEq)]
pub struct EfficiencyMap {
    /// Grid abscissae [rad/s], ascending.
    pub link_speeds_rad_s: Vec<f64>,
    /// Grid ordinates [N m], ascending.
    pub link_torques_nm: Vec<f64>,
    /// Row-major, `efficiency[i_torque * link_speeds_rad_s.len() + j_speed]`,
    /// in [0, 1]; NaN where the point lies outside the peak envelopes.
    pub efficiency: Vec<f64>,
}

impl EfficiencyMap {
    pub fn at(&self, i_torque: usize, j_speed: usize) -> f64 {
        self.efficiency[i_torque * self.link_speeds_rad_s.len() + j_speed]
    }
}

/// The highest steady speed without load at one bus voltage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoLoadSpeed {
    pub dc_bus_voltage_v: f64,
    pub rotor_speed_rad_s: f64,
    pub link_speed_rad_s: f64,
}

/// The PMSM's rated point (Table II) seen at the link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RatedPoint {
    pub dc_bus_voltage_v: f64,
    pub shaft_power_w: f64,
    pub rotor_speed_rad_s: f64,
    pub shaft_torque_nm: f64,
    pub link_speed_rad_s: f64,
    /// eta_gbx G T_shaft (eq. 6, motoring) [N m].
    pub link_torque_nm: f64,
}

/// Everything Fig. 9 draws.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorMaps {
    /// The bus voltage of the envelopes and the efficiency map (V_DC) [V].
    pub dc_bus_voltage_v: f64,
    /// PMSM-limited envelopes at the link, continuous and peak current;
    /// ascending speed from 0 to the no-load speed at V_DC (torque 0 there).
    pub pmsm_continuous: Vec<TorqueSpeedPoint>,
    pub pmsm_peak: Vec<TorqueSpeedPoint>,
    /// Gearbox-limited envelopes: T_lss_max flat from 0 to the mechanical
    /// input-speed limit at the link, then down to 0 (3 points each).
    pub gearbox_continuous: Vec<TorqueSpeedPoint>,
    pub gearbox_peak: Vec<TorqueSpeedPoint>,
    pub efficiency: EfficiencyMap,
    /// One per [`MAP_BUS_VOLTAGES_V`].
    pub no_load: Vec<NoLoadSpeed>,
    pub rated: RatedPoint,
}

/// The largest i_qm whose steady state (i_dm = 0, motoring K_e) fits the
/// voltage circle |v| <= v_max: (Gamma w_e L i)^2 + (R_s i + Gamma w_e K_e)^2 <= v_max^2.
/// None if even i_qm = -inf.. does not fit (speed voltage alone too large).
fn voltage_bound(pmsm: &Pmsm, w_r: f64, v_max: f64) -> Option<f64> {
    let w_e = pmsm.pole_pairs * w_r;
    let k_e = pmsm.back_emf_constant(1.0);
    let gw = pmsm.gamma * w_e;
    let a = (gw * pmsm.l_s).powi(2) + pmsm.r_s * pmsm.r_s;
    let b = pmsm.r_s * gw * k_e;
    let c = (gw * k_e).powi(2) - v_max * v_max;
    let disc = b * b - a * c;
    (disc >= 0.0).then(|| (-b + disc.sqrt()) / a)
}

/// Highest steady no-load rotor speed with bus voltage `v_dc`: T_out = 0,
/// so i_qm covers friction and windage, at the voltage limit.
pub fn no_load_rotor_speed(pmsm: &Pmsm, bridge: &Bridge, v_dc: f64) -> f64 {
    let v_max = bridge.efficiency * v_dc / 3f64.sqrt();
    let spare = |w: f64| match voltage_bound(pmsm, w, v_max) {
        Some(i) => i - pmsm.drag_torque(w) / pmsm.torque_per_amp(),
        None => -1.0,
    };
    let (mut lo, mut hi) = (0.0, 2.0 * v_max / (pmsm.pole_pairs * pmsm.back_emf_constant(1.0)));
    for _ in 0..100 {
        let w = 0.5 * (lo + hi);
        if spare(w) > 0.0 {
            lo = w;
        } else {
            hi = w;
        }
    }
    lo
}

/// The largest motoring link torque at rotor speed `w_r` with current
/// amplitude `i_max` and voltage `v_max`, or 0 beyond the no-load speed.
fn pmsm_envelope_torque(pmsm: &Pmsm, gbx: &Gearbox, w_r: f64, i_max: f64, v_max: f64) -> f64 {
    let (_, i_cur) = current_bounds(pmsm, w_r, i_max);
    let i = match voltage_bound(pmsm, w_r, v_max) {
        Some(i_v) => i_cur.min(i_v),
        None => return 0.0,
    };
    let t_out = pmsm.output_torque(i, w_r);
    gbx.link_torque(w_r, t_out).max(0.0)
}

/// The motor output torque T_hss >= 0 that gives link torque `t_lss` at
/// rotor speed `w_r` >= 0 (eq. 6 inverted; increasing in T_hss).
fn hss_torque_for(gbx: &Gearbox, w_r: f64, t_lss: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, t_lss / (gbx.efficiency * gbx.ratio));
    for _ in 0..80 {
        let x = 0.5 * (lo + hi);
        if gbx.link_torque(w_r, x) < t_lss {
            lo = x;
        } else {
            hi = x;
        }
    }
    0.5 * (lo + hi)
}

/// Steady-state overall efficiency T_lss w_lss / P_DC at one point, NaN
/// outside the peak envelopes.
fn efficiency_at(pmsm: &Pmsm, gbx: &Gearbox, bridge: &Bridge, a: &savgs_config::actuator::Actuator, w_lss: f64, t_lss: f64) -> f64 {
    let w_r = gbx.ratio * w_lss;
    if t_lss > a.link_torque_peak_nm || w_r > a.max_input_speed_rad_s {
        return f64::NAN;
    }
    if w_lss <= 0.0 || t_lss <= 0.0 {
        return 0.0;
    }
    let t_hss = hss_torque_for(gbx, w_r, t_lss);
    let i_qm = (t_hss + pmsm.drag_torque(w_r)) / pmsm.torque_per_amp();
    let k_e = pmsm.back_emf_constant(gbx.power_mode(w_r * pmsm.em_torque(i_qm)));
    let ss = pmsm.steady_state(i_qm, w_r, k_e);
    let v_max = bridge.efficiency * bridge.v_dc / 3f64.sqrt();
    if ss.i_d.hypot(ss.i_q) > a.current_peak_a || ss.v_d.hypot(ss.v_q) > v_max {
        return f64::NAN;
    }
    let p_dc = bridge.dc_power(Pmsm::bridge_power(ss.v_d, ss.v_q, ss.i_d, ss.i_q));
    t_lss * w_lss / p_dc
}

/// The steady-state actuator maps of paper Fig. 9 for `preset`.
pub fn actuator_maps(preset: &Preset) -> ActuatorMaps {
    let a = &preset.actuator;
    let pmsm = Pmsm::from_actuator(a);
    let gbx = Gearbox::from_actuator(a);
    let bridge = Bridge::from_actuator(a);
    let v_dc = a.dc_bus_voltage_v;
    let v_max = bridge.efficiency * v_dc / 3f64.sqrt();
    let w_nl = no_load_rotor_speed(&pmsm, &bridge, v_dc);

    let envelope = |i_max: f64| -> Vec<TorqueSpeedPoint> {
        (0..ENVELOPE_POINTS)
            .map(|k| {
                let w_r = w_nl * k as f64 / (ENVELOPE_POINTS - 1) as f64;
                let t = if k + 1 == ENVELOPE_POINTS { 0.0 } else { pmsm_envelope_torque(&pmsm, &gbx, w_r, i_max, v_max) };
                TorqueSpeedPoint { link_speed_rad_s: w_r / gbx.ratio, link_torque_nm: t }
            })
            .collect()
    };
    let w_lim = a.max_input_speed_rad_s / gbx.ratio;
    let flat = |t: f64| {
        vec![
            TorqueSpeedPoint { link_speed_rad_s: 0.0, link_torque_nm: t },
            TorqueSpeedPoint { link_speed_rad_s: w_lim, link_torque_nm: t },
            TorqueSpeedPoint { link_speed_rad_s: w_lim, link_torque_nm: 0.0 },
        ]
    };

    // Fig. 9's axes: 0..22 rad/s, 0..250 N m.
    let speeds: Vec<f64> = (0..=44).map(|j| 0.5 * j as f64).collect();
    let torques: Vec<f64> = (0..=50).map(|i| 5.0 * i as f64).collect();
    let mut eff = Vec::with_capacity(speeds.len() * torques.len());
    for &t in &torques {
        for &w in &speeds {
            eff.push(efficiency_at(&pmsm, &gbx, &bridge, a, w, t));
        }
    }

    let no_load = MAP_BUS_VOLTAGES_V
        .iter()
        .map(|&v| {
            let w_r = no_load_rotor_speed(&pmsm, &bridge, v);
            NoLoadSpeed { dc_bus_voltage_v: v, rotor_speed_rad_s: w_r, link_speed_rad_s: w_r / gbx.ratio }
        })
        .collect();

    let t_shaft = a.rated_power_w / a.rated_speed_rad_s;
    let rated = RatedPoint {
        dc_bus_voltage_v: 160.0,
        shaft_power_w: a.rated_power_w,
        rotor_speed_rad_s: a.rated_speed_rad_s,
        shaft_torque_nm: t_shaft,
        link_speed_rad_s: a.rated_speed_rad_s / gbx.ratio,
        link_torque_nm: gbx.link_torque(a.rated_speed_rad_s, t_shaft),
    };

    ActuatorMaps {
        dc_bus_voltage_v: v_dc,
        pmsm_continuous: envelope(a.current_continuous_a),
        pmsm_peak: envelope(a.current_peak_a),
        gearbox_continuous: flat(a.link_torque_continuous_nm),
        gearbox_peak: flat(a.link_torque_peak_nm),
        efficiency: EfficiencyMap { link_speeds_rad_s: speeds, link_torques_nm: torques, efficiency: eff },
        no_load,
        rated,
    }
}
