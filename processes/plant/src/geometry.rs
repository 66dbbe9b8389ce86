//! Front-view kinematics of one corner (paper Fig. 6, docs/model.md, "Link
//! geometry"):
//! the double-wishbone four-bar A-B-D-C, the strut E-F and the SAVGS link
//! G-F, eqs. (8)-(20).
//!
//! Plane coordinates: `[lateral from the centreline, outward; height above
//! the wheel centre at static equilibrium]` [m]. Angles about the
//! longitudinal axis from the lateral axis. The link rotation theta of the
//! controllers is `th_SL - th_SL_se`.

use crate::dual::{Dual, Real};
use savgs_config::vehicle::Axle;
use std::f64::consts::PI;

pub type P2 = [f64; 2];

/// The strut length and its partial derivatives at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strut {
    /// l_SD, eq. (8) [m].
    pub length: f64,
    /// dl_SD / dth_LW, eq. (14) [m/rad].
    pub dl_dth_lw: f64,
    /// dl_SD / dth_SL, eq. (20) [m/rad].
    pub dl_dth_sl: f64,
}

fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}
fn norm(a: P2) -> f64 {
    a[0].hypot(a[1])
}

/// One corner's front-view geometry, built from the preset's hardpoints and
/// the link length.
#[derive(Debug, Clone, PartialEq)]
pub struct CornerGeometry {
    /// Lower wishbone pivot A, upper pivot C, link pivot G (chassis).
    pub a: P2,
    pub c: P2,
    pub g: P2,
    /// Lower wishbone A-B, upper wishbone C-D and upright B-D lengths [m].
    pub l_ab: f64,
    pub l_cd: f64,
    pub l_bd: f64,
    /// Which of the two closures of the four-bar the design uses (+1 / -1).
    branch: f64,
    /// Sine and cosine of the upright angle (B to D) at static equilibrium.
    upright_se: (f64, f64),
    /// Wheel centre H relative to B at static equilibrium [m].
    hub_from_b: P2,
    /// AE*, EE* [m] (strut lower eye E relative to the lower wishbone).
    pub ae: f64,
    pub ee: f64,
    /// Single-link length l_SL [m].
    pub l_sl: f64,
    /// Lower wishbone angle at static equilibrium th_LW_se [rad].
    pub th_lw_se: f64,
    /// Link angle at static equilibrium th_SL_se [rad], eq. (16).
    pub th_sl_se: f64,
    /// alpha_0 .. alpha_6 of eq. (10).
    pub al: [f64; 7],
}

impl CornerGeometry {
    pub fn new(axle: &Axle, link_length_m: f64) -> CornerGeometry {
        let h = &axle.hardpoints;
        let (a, b, c, d, g) = (h.lower_pivot, h.lower_ball_joint, h.upper_pivot, h.upper_ball_joint, h.link_pivot);
        let hub = [axle.track_m / 2.0, 0.0];
        let l_ab = norm(sub(b, a));
        let l_cd = norm(sub(d, c));
        let l_bd = norm(sub(d, b));
        let th_lw_se = (b[1] - a[1]).atan2(b[0] - a[0]);
        // Closure branch: the side of the line B-C on which D lies.
        let bc = sub(c, b);
        let bd = sub(d, b);
        let cross = bc[0] * bd[1] - bc[1] * bd[0];
        let branch = if cross < 0.0 { 1.0 } else { -1.0 };
        let mut geo = CornerGeometry {
            a,
            c,
            g,
            l_ab,
            l_cd,
            l_bd,
            branch,
            upright_se: bd[1].atan2(bd[0]).sin_cos(),
            hub_from_b: sub(hub, b),
            ae: h.ae_star_m,
            ee: h.ee_star_m,
            l_sl: link_length_m,
            th_lw_se,
            th_sl_se: 0.0,
            al: [0.0; 7],
        };
        geo.al = geo.alphas();
        geo.th_sl_se = geo.th_sl_static(th_lw_se);
        geo
    }

    /// A copy with another link length (the Fig. 7 study).
    pub fn with_link_length(&self, l_sl: f64) -> CornerGeometry {
        let mut g = self.clone();
        g.l_sl = l_sl;
        g
    }

    /// g = A - G: (AG_y, AG_z).
    pub fn ag(&self) -> P2 {
        sub(self.a, self.g)
    }

    /// Eq. (10a-g): the coefficients alpha_0..alpha_6.
    pub fn alphas(&self) -> [f64; 7] {
        let [agy, agz] = self.ag();
        let (ae, ee) = (self.ae, self.ee);
        [
            agy * agy + agz * agz + ae * ae + ee * ee,
            2.0 * (agy * ae - agz * ee),
            2.0 * (agy * ee + agz * ae),
            -2.0 * agy,
            -2.0 * agz,
            -2.0 * ae,
            -2.0 * ee,
        ]
    }

    /// Eq. (9a, 9b): a0(th_LW) and a1(th_LW, th_SL).
    pub fn a0_a1(&self, th_lw: f64, th_sl: f64) -> (f64, f64) {
        let al = &self.al;
        let (s1, c1) = th_lw.sin_cos();
        let (s2, c2) = th_sl.sin_cos();
        let (s12, c12) = (th_lw - th_sl).sin_cos();
        (al[0] + al[1] * c1 + al[2] * s1, al[3] * c2 + al[4] * s2 + al[5] * c12 + al[6] * s12)
    }

    /// Eq. (8): strut length l_SD = |EF|.
    pub fn strut_length(&self, th_lw: f64, th_sl: f64) -> f64 {
        self.strut(th_lw, th_sl).length
    }

    /// Eq. (14): dl_SD / dth_LW.
    pub fn dl_dth_lw(&self, th_lw: f64, th_sl: f64) -> f64 {
        self.strut(th_lw, th_sl).dl_dth_lw
    }

    /// Eq. (20): dl_SD / dth_SL.
    pub fn dl_dth_sl(&self, th_lw: f64, th_sl: f64) -> f64 {
        self.strut(th_lw, th_sl).dl_dth_sl
    }

    /// Eqs. (8), (9), (14) and (20) from one set of sines and cosines: the
    /// strut length and its partial derivatives.
    pub fn strut(&self, th_lw: f64, th_sl: f64) -> Strut {
        let al = &self.al;
        let (s1, c1) = th_lw.sin_cos();
        let (s2, c2) = th_sl.sin_cos();
        let (s12, c12) = (th_lw - th_sl).sin_cos();
        let a0 = al[0] + al[1] * c1 + al[2] * s1;
        let a1 = al[3] * c2 + al[4] * s2 + al[5] * c12 + al[6] * s12;
        let l = (self.l_sl * self.l_sl + a1 * self.l_sl + a0).sqrt();
        Strut {
            length: l,
            dl_dth_lw: (-al[1] * s1 + al[2] * c1 - self.l_sl * (al[5] * s12 - al[6] * c12)) / (2.0 * l),
            dl_dth_sl: self.l_sl / (2.0 * l) * (-al[3] * s2 + al[4] * c2 + al[5] * s12 - al[6] * c12),
        }
    }

    /// Eq. (16): the link angle th_SL_se aligned with the strut and pointing
    /// away from E (two-argument arctangent, docs/model.md, "Link geometry").
    pub fn th_sl_static(&self, th_lw: f64) -> f64 {
        let [agy, agz] = self.ag();
        let (s1, c1) = th_lw.sin_cos();
        (agz + self.ae * s1 - self.ee * c1).atan2(agy + self.ae * c1 + self.ee * s1) - PI
    }

    /// Eq. (19): link torque about G from the strut force F_SD (compression
    /// positive), in the direction of increasing th_SL.
    pub fn link_torque(&self, strut_force: f64, th_lw: f64, th_sl: f64) -> f64 {
        strut_force * self.dl_dth_sl(th_lw, th_sl)
    }

    /// The strut's lower eye E (the convention of docs/model.md, "Link geometry").
    pub fn strut_lower_eye(&self, th_lw: f64) -> P2 {
        let (s1, c1) = th_lw.sin_cos();
        [self.a[0] + self.ae * c1 + self.ee * s1, self.a[1] + self.ae * s1 - self.ee * c1]
    }

    /// The strut's upper eye F = G + l_SL (cos th_SL, sin th_SL).
    pub fn strut_upper_eye(&self, th_sl: f64) -> P2 {
        let (s, c) = th_sl.sin_cos();
        [self.g[0] + self.l_sl * c, self.g[1] + self.l_sl * s]
    }

    /// The wheel centre H as a function of the lower wishbone angle, by
    /// closing the four-bar A-B-D-C (generic for exact derivatives).
    pub fn hub<T: Real>(&self, th_lw: T) -> [T; 2] {
        let k = T::cst;
        let (st, ct) = th_lw.sin_cos();
        let bx = k(self.a[0]) + k(self.l_ab) * ct;
        let by = k(self.a[1]) + k(self.l_ab) * st;
        let dx = k(self.c[0]) - bx;
        let dy = k(self.c[1]) - by;
        let d2 = dx * dx + dy * dy;
        let d = d2.sqrt();
        let a = (k(self.l_bd * self.l_bd - self.l_cd * self.l_cd) + d2) / (k(2.0) * d);
        let h = (k(self.l_bd * self.l_bd) - a * a).sqrt();
        let (ux, uy) = (dx / d, dy / d);
        let px = bx + a * ux + k(self.branch) * h * uy;
        let py = by + a * uy - k(self.branch) * h * ux;
        // The upright's rotation from static equilibrium, from the
        // direction of B-D (|BD| = l_BD by construction) and its angle at
        // static equilibrium, without an arctangent.
        let (su, cu) = self.upright_se;
        let (ex, ey) = ((px - bx) / k(self.l_bd), (py - by) / k(self.l_bd));
        let (c, s) = (ex * k(cu) + ey * k(su), ey * k(cu) - ex * k(su));
        let [hx, hy] = self.hub_from_b;
        [bx + k(hx) * c - k(hy) * s, by + k(hx) * s + k(hy) * c]
    }

    /// Wheel centre (lateral, height) and its first and second derivatives
    /// with respect to th_LW.
    pub fn hub_derivatives(&self, th_lw: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        let t = Dual { re: Dual::var(th_lw), du: Dual { re: 1.0, du: 0.0 } };
        let [y, z] = self.hub(t);
        ([y.re.re, z.re.re], [y.re.du, z.re.du], [y.du.du, z.du.du])
    }

    /// Installation ratio -dl_SD/dz_I (strut compression per unit of bump;
    /// the tire contact point moves vertically with the wheel centre,
    /// eq. (11)'s small-camber assumption), positive.
    pub fn installation_ratio(&self, th_lw: f64, th_sl: f64) -> f64 {
        let (_, dh, _) = self.hub_derivatives(th_lw);
        -self.dl_dth_lw(th_lw, th_sl) / dh[1]
    }

    /// The lower wishbone angle at which the wheel centre is at height `z`
    /// (Newton on the four-bar).
    pub fn th_lw_at_height(&self, z: f64) -> f64 {
        let mut th = self.th_lw_se;
        for _ in 0..50 {
            let (h, dh, _) = self.hub_derivatives(th);
            let step = (h[1] - z) / dh[1];
            th -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        th
    }
}

/// The wheel-centre path of [`CornerGeometry::hub_derivatives`] tabulated
/// over the lower wishbone's travel and interpolated by quintic Hermite
/// splines through the exact value, first and second derivative at every
/// node. The interpolant's derivatives are the exact derivatives of the
/// interpolant, so the equations of motion built on it stay consistent
/// (the energy books close as with the four-bar itself); with nodes every
/// 2.5 mrad it is the four-bar's path to rounding (measured: 4e-16 m in
/// position, 6e-13 m/rad in slope, 2e-9 m/rad^2 in curvature). Outside the
/// table the four-bar is evaluated directly.
#[derive(Debug, Clone, PartialEq)]
pub struct HubTable {
    th0: f64,
    step: f64,
    /// Per node: value, first and second derivative of (lateral, height).
    nodes: Vec<[[f64; 3]; 2]>,
    geo: CornerGeometry,
}

impl HubTable {
    /// Half the wishbone travel tabulated about th_LW_se [rad].
    pub const HALF_RANGE_RAD: f64 = 0.6;
    /// Node spacing [rad].
    pub const STEP_RAD: f64 = 0.0025;

    pub fn new(geo: &CornerGeometry) -> HubTable {
        let n = (2.0 * Self::HALF_RANGE_RAD / Self::STEP_RAD).round() as usize;
        let th0 = geo.th_lw_se - Self::HALF_RANGE_RAD;
        let nodes = (0..=n)
            .map(|i| {
                let (h, d1, d2) = geo.hub_derivatives(th0 + i as f64 * Self::STEP_RAD);
                [[h[0], d1[0], d2[0]], [h[1], d1[1], d2[1]]]
            })
            .collect();
        HubTable { th0, step: Self::STEP_RAD, nodes, geo: geo.clone() }
    }

    /// As [`CornerGeometry::hub_derivatives`].
    pub fn eval(&self, th_lw: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        let x = (th_lw - self.th0) / self.step;
        let i = x.floor();
        if !(i >= 0.0 && (i as usize) + 1 < self.nodes.len()) {
            return self.geo.hub_derivatives(th_lw);
        }
        let (i, u) = (i as usize, x - i);
        let (a, b) = (&self.nodes[i], &self.nodes[i + 1]);
        let (u2, u3) = (u * u, u * u * u);
        let (u4, u5) = (u3 * u, u3 * u2);
        // Quintic Hermite basis on [0, 1] and its first two derivatives.
        let w = [
            1.0 - 10.0 * u3 + 15.0 * u4 - 6.0 * u5,
            u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5,
            0.5 * (u2 - 3.0 * u3 + 3.0 * u4 - u5),
            0.5 * (u3 - 2.0 * u4 + u5),
            -4.0 * u3 + 7.0 * u4 - 3.0 * u5,
            10.0 * u3 - 15.0 * u4 + 6.0 * u5,
        ];
        let w1 = [
            -30.0 * u2 + 60.0 * u3 - 30.0 * u4,
            1.0 - 18.0 * u2 + 32.0 * u3 - 15.0 * u4,
            0.5 * (2.0 * u - 9.0 * u2 + 12.0 * u3 - 5.0 * u4),
            0.5 * (3.0 * u2 - 8.0 * u3 + 5.0 * u4),
            -12.0 * u2 + 28.0 * u3 - 15.0 * u4,
            30.0 * u2 - 60.0 * u3 + 30.0 * u4,
        ];
        let w2 = [
            -60.0 * u + 180.0 * u2 - 120.0 * u3,
            -36.0 * u + 96.0 * u2 - 60.0 * u3,
            0.5 * (2.0 - 18.0 * u + 36.0 * u2 - 20.0 * u3),
            0.5 * (6.0 * u - 24.0 * u2 + 20.0 * u3),
            -24.0 * u + 84.0 * u2 - 60.0 * u3,
            60.0 * u - 180.0 * u2 + 120.0 * u3,
        ];
        let dt = self.step;
        let mut out = ([0.0; 2], [0.0; 2], [0.0; 2]);
        for k in 0..2 {
            let c = [a[k][0], dt * a[k][1], dt * dt * a[k][2], dt * dt * b[k][2], dt * b[k][1], b[k][0]];
            let dot = |w: &[f64; 6]| c.iter().zip(w).map(|(c, w)| c * w).sum::<f64>();
            out.0[k] = dot(&w);
            out.1[k] = dot(&w1) / dt;
            out.2[k] = dot(&w2) / (dt * dt);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use savgs_config::Preset;
    use std::path::Path;

    fn preset() -> Preset {
        Preset::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/presets/sports-car")).unwrap()
    }

    fn corners() -> [(&'static str, CornerGeometry); 2] {
        let p = preset();
        [
            ("front", CornerGeometry::new(&p.vehicle.front, p.actuator.link_length_front_m)),
            ("rear", CornerGeometry::new(&p.vehicle.rear, p.actuator.link_length_rear_m)),
        ]
    }

    #[test]
    fn eq8_matches_the_constructed_points() {
        for (name, g) in corners() {
            for i in 0..=36 {
                let th_lw = g.th_lw_se - 0.1 + 0.2 * i as f64 / 36.0;
                let th_sl = g.th_sl_se + PI * i as f64 / 36.0;
                let e = g.strut_lower_eye(th_lw);
                let f = g.strut_upper_eye(th_sl);
                let l = norm(sub(f, e));
                assert!((g.strut_length(th_lw, th_sl) - l).abs() < 1e-12, "{name}: eq. (8) {l}");
            }
        }
    }

    #[test]
    fn eqs14_20_match_central_differences_of_eq8() {
        for (name, g) in corners() {
            for (i, dlw) in (0..=180).flat_map(|i| [-0.1, 0.0, 0.1].map(|d| (i, d))) {
                let th_sl = g.th_sl_se + (i as f64).to_radians();
                let th_lw = g.th_lw_se + dlw;
                let h = 1e-6;
                let fd_lw = (g.strut_length(th_lw + h, th_sl) - g.strut_length(th_lw - h, th_sl)) / (2.0 * h);
                let fd_sl = (g.strut_length(th_lw, th_sl + h) - g.strut_length(th_lw, th_sl - h)) / (2.0 * h);
                let a14 = g.dl_dth_lw(th_lw, th_sl);
                let a20 = g.dl_dth_sl(th_lw, th_sl);
                assert!((a14 - fd_lw).abs() <= 1e-6 * a14.abs(), "{name} {i} deg: eq. (14) {a14} vs {fd_lw}");
                // eq. (20) vanishes at 0 and 180 deg: relative to its scale l_SL.
                assert!((a20 - fd_sl).abs() <= 1e-6 * a20.abs().max(1e-3 * g.l_sl), "{name} {i} deg: eq. (20) {a20} vs {fd_sl}");
            }
        }
    }

    #[test]
    fn link_at_static_angle_is_aligned_and_longest() {
        for (name, g) in corners() {
            let e = g.strut_lower_eye(g.th_lw_se);
            let eg = norm(sub(g.g, e));
            let l0 = g.strut_length(g.th_lw_se, g.th_sl_se);
            assert!((l0 - (eg + g.l_sl)).abs() < 1e-12, "{name}");
            assert!(g.dl_dth_sl(g.th_lw_se, g.th_sl_se).abs() < 1e-12, "{name}");
            let l180 = g.strut_length(g.th_lw_se, g.th_sl_se + PI);
            assert!((l0 - l180 - 2.0 * g.l_sl).abs() < 1e-12, "{name}");
        }
    }

    #[test]
    fn static_installation_ratio_is_056() {
        for (name, g) in corners() {
            let ir = g.installation_ratio(g.th_lw_se, g.th_sl_se);
            assert!((ir - 0.56).abs() <= 0.01, "{name}: installation ratio {ir}");
        }
    }

    #[test]
    fn link_held_at_zero_is_a_conventional_strut() {
        for (name, g) in corners() {
            let f_se = g.strut_upper_eye(g.th_sl_se);
            let k = 1.0e5;
            let l_free = g.strut_length(g.th_lw_se, g.th_sl_se) + 0.02;
            for i in 0..=20 {
                let th_lw = g.th_lw_se - 0.15 + 0.3 * i as f64 / 20.0;
                let conv = |t: f64| norm(sub(f_se, g.strut_lower_eye(t)));
                let l = g.strut_length(th_lw, g.th_sl_se);
                assert!((l - conv(th_lw)).abs() < 1e-12, "{name}: length");
                assert!((k * (l_free - l) - k * (l_free - conv(th_lw))).abs() < 1e-6, "{name}: force");
                let h = 1e-6;
                let d_conv = (conv(th_lw + h) - conv(th_lw - h)) / (2.0 * h);
                assert!((g.dl_dth_lw(th_lw, g.th_sl_se) - d_conv).abs() < 1e-8, "{name}: derivative");
            }
        }
    }

    #[test]
    fn the_hub_table_is_the_four_bar() {
        for (name, g) in corners() {
            let t = HubTable::new(&g);
            let mut worst = [0.0f64; 3];
            for i in 0..2000 {
                let th = g.th_lw_se - 0.55 + 1.1 * (i as f64 + 0.37) / 2000.0;
                let (e, e1, e2) = g.hub_derivatives(th);
                let (h, h1, h2) = t.eval(th);
                for k in 0..2 {
                    worst[0] = worst[0].max((h[k] - e[k]).abs());
                    worst[1] = worst[1].max((h1[k] - e1[k]).abs());
                    worst[2] = worst[2].max((h2[k] - e2[k]).abs());
                }
            }
            println!("{name}: largest differences from the four-bar {worst:?}");
            assert!(worst[0] < 1e-14 && worst[1] < 1e-11 && worst[2] < 1e-8, "{name}: {worst:?}");
            // Outside the table: the four-bar itself.
            assert_eq!(t.eval(g.th_lw_se + 0.7), g.hub_derivatives(g.th_lw_se + 0.7));
        }
    }

    #[test]
    fn hub_derivatives_are_exact() {
        for (name, g) in corners() {
            let th = g.th_lw_se + 0.05;
            let (_, d1, dd) = g.hub_derivatives(th);
            let h = 1e-5;
            for k in 0..2 {
                let f = |t: f64| g.hub(t)[k];
                let fd1 = (f(th + h) - f(th - h)) / (2.0 * h);
                let fd2 = (f(th + h) - 2.0 * f(th) + f(th - h)) / (h * h);
                assert!((d1[k] - fd1).abs() < 1e-8, "{name}");
                assert!((dd[k] - fd2).abs() < 1e-4, "{name}");
            }
            let hub0 = g.hub(g.th_lw_se);
            assert!(hub0[1].abs() < 1e-12, "{name}: the wheel centre is the origin of the heights");
        }
    }
}
