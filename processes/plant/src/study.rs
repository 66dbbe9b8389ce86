//! The static link-length study of paper Fig. 7: normalised SAVGS torque
//! against normalised tire-load increment, from the geometry equations
//! (8)-(20) alone, for the front corner (FL; FR is its mirror image).

use crate::geometry::CornerGeometry;
use savgs_config::{Corner, Preset};
use std::f64::consts::PI;

/// One point of a curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyPoint {
    /// Link rotation from the static-equilibrium position [deg].
    pub rotation_deg: f64,
    /// Tire-load increment dF_tz (eq. 13) over the reference link's maximum.
    pub df_norm: f64,
    /// Torque the actuator needs to hold the link, -T_G (eq. 19), over the
    /// reference link's maximum.
    pub torque_norm: f64,
}

/// The curve of one link length.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkCurve {
    /// Link length l_SL [m].
    pub length_m: f64,
    /// l_SL / reference length (0.25 .. 1.75).
    pub length_ratio: f64,
    /// Rotations 0, 1, .., 180 deg.
    pub points: Vec<StudyPoint>,
    /// The 45, 90 and 135 deg points (the paper's markers).
    pub markers: [StudyPoint; 3],
}

/// The whole study.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkStudy {
    pub corner: Corner,
    /// The paper's reference link, 28 mm [m].
    pub reference_length_m: f64,
    /// Maximum dF_tz of the reference link over 0..180 deg [N] (at 180 deg).
    pub df_max_ref_n: f64,
    /// Maximum holding torque -T_G of the reference link over 0..180 deg [N m].
    pub torque_max_ref_nm: f64,
    /// Seven curves, l_SL = 0.25, 0.5, .., 1.75 x the reference.
    pub curves: Vec<LinkCurve>,
}

/// dF_tz and -T_G [N, N m] of `geo` at link rotation `rot` [rad], the
/// wishbone held at its static angle and the strut preloaded for the static
/// tire load `f_tz` and unsprung mass `m_u` (eq. 18).
fn load_and_torque(geo: &CornerGeometry, k: f64, f_tz: f64, m_u: f64, g: f64, rot: f64) -> (f64, f64) {
    let th_lw = geo.th_lw_se;
    let (_, dh, _) = geo.hub_derivatives(th_lw);
    let l_se = geo.strut_length(th_lw, geo.th_sl_se);
    // Eq. (18), with the tire load pushing the wheel up.
    let f_sd_se = -(f_tz - m_u * g) * dh[1] / geo.dl_dth_lw(th_lw, geo.th_sl_se);
    let th_sl = geo.th_sl_se + rot;
    let l = geo.strut_length(th_lw, th_sl);
    // Eq. (15): the extra compression force.
    let df_sd = k * (l_se - l);
    // Eq. (13): dF_tz = dF_SD (dl_SD/dth_LW) (dth_LW/dz_I), compression up.
    let df_tz = df_sd * (-geo.dl_dth_lw(th_lw, th_sl)) / dh[1];
    // Eq. (19): T_G = F_SD dl_SD/dth_SL; the actuator holds -T_G.
    let t_g = geo.link_torque(f_sd_se + df_sd, th_lw, th_sl);
    (df_tz, -t_g)
}

/// Paper Fig. 7 for the front corner.
pub fn link_length_study(preset: &Preset) -> LinkStudy {
    let veh = &preset.vehicle;
    let axle = &veh.front;
    let g = veh.gravity_mps2;
    let f_tz = veh.front_weight_fraction * veh.total_mass_kg * g / 2.0;
    let base = CornerGeometry::new(axle, preset.actuator.link_length_front_m);
    let k = axle.spring_stiffness_n_per_m;
    let l_ref = 0.028;
    let reference = base.with_link_length(l_ref);
    let (mut df_max, mut t_max) = (0.0f64, 0.0f64);
    for deg in 0..=180 {
        let (df, t) = load_and_torque(&reference, k, f_tz, axle.unsprung_mass_kg, g, (deg as f64).to_radians());
        df_max = df_max.max(df);
        t_max = t_max.max(t);
    }
    let curves = (1..=7)
        .map(|i| {
            let ratio = 0.25 * i as f64;
            let geo = base.with_link_length(ratio * l_ref);
            let point = |deg: f64| {
                let (df, t) = load_and_torque(&geo, k, f_tz, axle.unsprung_mass_kg, g, deg * PI / 180.0);
                StudyPoint { rotation_deg: deg, df_norm: df / df_max, torque_norm: t / t_max }
            };
            LinkCurve {
                length_m: ratio * l_ref,
                length_ratio: ratio,
                points: (0..=180).map(|d| point(d as f64)).collect(),
                markers: [point(45.0), point(90.0), point(135.0)],
            }
        })
        .collect();
    LinkStudy { corner: Corner::FrontLeft, reference_length_m: l_ref, df_max_ref_n: df_max, torque_max_ref_nm: t_max, curves }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn fig7_shorter_links_give_more_load_per_torque() {
        let p = Preset::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/presets/sports-car")).unwrap();
        let s = link_length_study(&p);
        assert_eq!(s.curves.len(), 7);
        let reference = &s.curves[3];
        assert!((reference.length_m - 0.028).abs() < 1e-15);
        let max = |c: &LinkCurve, f: fn(&StudyPoint) -> f64| c.points.iter().map(f).fold(f64::MIN, f64::max);
        assert!((max(reference, |p| p.df_norm) - 1.0).abs() < 1e-12);
        assert!((max(reference, |p| p.torque_norm) - 1.0).abs() < 1e-12);
        let ratios: Vec<f64> = s.curves.iter().map(|c| max(c, |p| p.df_norm) / max(c, |p| p.torque_norm)).collect();
        for w in ratios.windows(2) {
            assert!(w[0] > w[1], "load per torque must fall with link length: {ratios:?}");
        }
        for c in &s.curves {
            assert!(c.points[0].df_norm.abs() < 1e-12 && c.points[0].torque_norm.abs() < 1e-9);
            assert_eq!(c.markers[1].rotation_deg, 90.0);
            // The load increment grows monotonically with rotation.
            assert!(c.points.windows(2).all(|w| w[1].df_norm >= w[0].df_norm - 1e-12));
        }
    }
}
