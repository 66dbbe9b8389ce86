//! The multibody model: generalized coordinates, mass matrix, velocity-
//! product terms and generalized forces (Lagrange's equations for point
//! masses, d'Alembert form `M(q) q'' = sum_k J_k^T (F_k - m_k Jdot_k q')`).
//!
//! Coordinates (`NQ` = 18): chassis x, y, z (world position of the sprung
//! centre of mass), roll, pitch, yaw (Z-Y-X Euler angles, ISO axes: x
//! forward, y left, z up); the lower wishbone angle th_LW of each corner;
//! the link rotation theta of each corner; the wheel spin angle of each
//! corner relative to the chassis.
//!
//! Kinetic energy: the sprung mass is seven point masses (a centre mass and
//! three pairs on the principal axes, 2 m from the centre) that reproduce
//! its mass and principal inertias exactly; each corner's unsprung mass is a
//! point at the wheel centre; each wheel's spin inertia turns about the
//! chassis y axis at (spin relative to the chassis + chassis pitch rate);
//! link (+ reflected rotor and gearbox) and driveline inertias turn
//! relative to the chassis.
//! Exact Jacobians and velocity-product terms (dual numbers) make the power
//! of every force equal to its generalized force times q', so energy is
//! conserved in continuous time apart from the named inputs and losses.

use crate::dual::{Dual, Real};
use crate::geometry::CornerGeometry;
use crate::io::LinkDrive;
use crate::safe_state::SafeCircuit;
use crate::{aero, powertrain, tire};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use savgs_config::vehicle::{Aero, Brakes, Powertrain, Tire};

pub const NQ: usize = 18;
/// Accumulated energy terms integrated with the state.
pub const NE: usize = 10;
/// Full state: q, q', longitudinal and lateral slip states, energy terms.
pub const NS: usize = 2 * NQ + 8 + NE;

pub type VecQ = SVector<f64, NQ>;
pub type MatQ = SMatrix<f64, NQ, NQ>;
pub type State = SVector<f64, NS>;

pub const IX: usize = 0;
pub const IZ: usize = 2;
pub const IROLL: usize = 3;
pub const IPITCH: usize = 4;
pub const IYAW: usize = 5;
pub const fn ith(c: usize) -> usize {
    6 + c
}
pub const fn ilink(c: usize) -> usize {
    10 + c
}
pub const fn ispin(c: usize) -> usize {
    14 + c
}
pub const fn ikappa(c: usize) -> usize {
    2 * NQ + c
}
pub const fn islip_y(c: usize) -> usize {
    2 * NQ + 4 + c
}
/// Index of an energy accumulator in the state.
pub const fn ien(e: usize) -> usize {
    2 * NQ + 8 + e
}
pub const E_ENGINE: usize = 0;
pub const E_AERO: usize = 1;
pub const E_SLIP: usize = 2;
pub const E_ROLLING: usize = 3;
pub const E_DAMPER: usize = 4;
pub const E_TIRE_DAMPING: usize = 5;
pub const E_DIFF: usize = 6;
pub const E_BRAKES: usize = 7;
pub const E_LINK_FRICTION: usize = 8;
/// Actuator work on the links, integrated (the exact value is sum T dtheta).
pub const E_LINK_PORT: usize = 9;

/// One corner's fixed parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct CornerParams {
    pub geo: CornerGeometry,
    pub front: bool,
    /// +1 left, -1 right.
    pub side: f64,
    /// Axle position ahead of the sprung centre of mass [m].
    pub x_axle: f64,
    /// Wheel-centre height above the sprung centre of mass at static equilibrium [m].
    pub z_hub0: f64,
    /// tan of the side-view angle of the wheel-centre path.
    pub tan_side: f64,
    pub unsprung_mass: f64,
    pub tire_radius: f64,
    pub rolling_radius: f64,
    pub wheel_inertia: f64,
    pub spring_k: f64,
    pub damper_c: f64,
    /// Strut free length [m] (preload from the static equilibrium, eq. 18).
    pub strut_free_length: f64,
    /// Static tire load [N] at the design equilibrium.
    pub static_tire_load: f64,
}

/// Everything the equations of motion need, fixed for a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub corners: [CornerParams; 4],
    /// Sprung point masses: chassis-frame position, mass.
    pub chassis_points: [([f64; 3], f64); 7],
    pub gravity: f64,
    pub tire: Tire,
    pub tire_k: f64,
    pub tire_c: f64,
    pub aero: Aero,
    pub powertrain: Powertrain,
    pub brakes: Brakes,
    /// Anti-roll bar rate per axle (front, rear) [N/m].
    pub antiroll: [f64; 2],
    /// Chassis-frame points where drag and the front / rear downforce act.
    pub drag_point: [f64; 3],
    pub downforce_points: [[f64; 3]; 2],
    /// Link inertia about G including the reflected rotor and gearbox [kg m^2].
    pub link_inertia: f64,
    pub gear_ratio: f64,
    /// What brakes an unpowered link (friction, windage, the safe state's circuit).
    pub safe_state: SafeCircuit,
    pub carrier_inertia: f64,
}

/// Inputs held over one actuator period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Throttle pedal, 0..1 (the engine torque follows it at once).
    pub throttle: f64,
    /// Brake applied, 0..1 of full torque: the pedal after the hydraulic
    /// pressure lag (`Brakes::pressure_time_constant_s`).
    pub brake: f64,
    pub links: [LinkDrive; 4],
}

/// Per-corner quantities of one evaluation, for the outputs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CornerAux {
    pub strut_force: f64,
    pub strut_length: f64,
    pub tire_load: f64,
    pub fx: f64,
    pub installation_ratio: f64,
    pub hub_world: [f64; 3],
}

/// What one evaluation of the equations of motion leaves behind.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Aux {
    pub corners: [CornerAux; 4],
    pub kinetic: f64,
    pub potential_gravity: f64,
    pub spring: f64,
}

/// R = Rz(yaw) Ry(pitch) Rx(roll): chassis to world.
pub fn rotation<T: Real>(roll: T, pitch: T, yaw: T) -> [[T; 3]; 3] {
    let (sr, cr) = (roll.sin(), roll.cos());
    let (sp, cp) = (pitch.sin(), pitch.cos());
    let (sy, cy) = (yaw.sin(), yaw.cos());
    [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], [-sp, cp * sr, cp * cr]]
}

fn mat3(m: [[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::new(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2])
}

/// The chassis rotation, its partial derivatives with respect to the three
/// angles, and its first and second time derivatives at angle rates `w`.
pub struct Pose {
    pub r: Matrix3<f64>,
    pub dr: [Matrix3<f64>; 3],
    pub rdot: Matrix3<f64>,
    pub rddot: Matrix3<f64>,
}

impl Pose {
    pub fn new(a: [f64; 3], w: [f64; 3]) -> Pose {
        let mut dr = [Matrix3::zeros(); 3];
        for (k, d) in dr.iter_mut().enumerate() {
            let v = |i: usize| Dual { re: a[i], du: if i == k { 1.0 } else { 0.0 } };
            let m = rotation(v(0), v(1), v(2));
            *d = mat3(m.map(|row| row.map(|x| x.du)));
        }
        let v = |i: usize| Dual { re: Dual { re: a[i], du: w[i] }, du: Dual { re: w[i], du: 0.0 } };
        let m = rotation(v(0), v(1), v(2));
        Pose {
            r: mat3(m.map(|row| row.map(|x| x.re.re))),
            dr,
            rdot: mat3(m.map(|row| row.map(|x| x.re.du))),
            rddot: mat3(m.map(|row| row.map(|x| x.du.du))),
        }
    }
}

/// A Jacobian with at most seven non-zero columns: the six chassis
/// coordinates and one more (`extra`).
struct Jac {
    cols: [Vector3<f64>; 7],
    extra: usize,
}

impl Jac {
    fn idx(&self, k: usize) -> usize {
        if k < 6 {
            k
        } else {
            self.extra
        }
    }
    fn add_mass(&self, m: f64, mm: &mut MatQ) {
        for a in 0..7 {
            for b in 0..7 {
                mm[(self.idx(a), self.idx(b))] += m * self.cols[a].dot(&self.cols[b]);
            }
        }
    }
    fn add_force(&self, f: &Vector3<f64>, rhs: &mut VecQ) {
        for a in 0..7 {
            rhs[self.idx(a)] += self.cols[a].dot(f);
        }
    }
}

/// Jacobian of a chassis-fixed point `r` (chassis frame).
fn chassis_jac(p: &Pose, r: &Vector3<f64>) -> Jac {
    Jac { cols: [Vector3::x(), Vector3::y(), Vector3::z(), p.dr[0] * r, p.dr[1] * r, p.dr[2] * r, Vector3::zeros()], extra: 0 }
}

/// Chassis-frame wheel centre of corner `c` and its first and second
/// derivatives with respect to th_LW.
pub fn hub_local(cp: &CornerParams, th: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let (h, d1, d2) = cp.geo.hub_derivatives(th);
    let z0 = cp.geo.hub(cp.geo.th_lw_se)[1];
    (
        Vector3::new(cp.x_axle + cp.tan_side * (h[1] - z0), cp.side * h[0], cp.z_hub0 + h[1] - z0),
        Vector3::new(cp.tan_side * d1[1], cp.side * d1[0], d1[1]),
        Vector3::new(cp.tan_side * d2[1], cp.side * d2[0], d2[1]),
    )
}

/// A wheel's spin inertia about its axle, which is parallel to the chassis
/// y axis: T = I/2 (w_spin + w_y)^2 with the chassis body rate
/// w_y = a(q) . q' (Z-Y-X angles: cos(roll) pitch' + cos(pitch) sin(roll) yaw').
/// Lagrange's equation of T adds I a a^T to the mass matrix and
/// -I a (a' . q') - I s (a' - A^T q') to the right-hand side, with
/// s = a . q', A = da/dq, a' = A q'. This carries the reaction of the wheels'
/// angular acceleration to the chassis (pitch).
fn wheel_spin_inertia(inertia: f64, spin: usize, q: &VecQ, v: &VecQ, mass: &mut MatQ, rhs: &mut VecQ) {
    let (sr, cr) = q[IROLL].sin_cos();
    let (sp, cp) = q[IPITCH].sin_cos();
    let (wr, wp, wy) = (v[IROLL], v[IPITCH], v[IYAW]);
    let idx = [spin, IPITCH, IYAW];
    let a = [1.0, cr, cp * sr];
    let a_dot = [0.0, -sr * wr, cp * cr * wr - sp * sr * wp];
    // A^T q' on (roll, pitch).
    let at_roll = -sr * wp + cp * cr * wy;
    let at_pitch = -sp * sr * wy;
    let s = a[0] * v[spin] + a[1] * wp + a[2] * wy;
    let adq = a_dot[1] * wp + a_dot[2] * wy;
    for i in 0..3 {
        for j in 0..3 {
            mass[(idx[i], idx[j])] += inertia * a[i] * a[j];
        }
        rhs[idx[i]] -= inertia * a[i] * adq;
    }
    rhs[IPITCH] -= inertia * s * (a_dot[1] - at_pitch);
    rhs[IYAW] -= inertia * s * a_dot[2];
    rhs[IROLL] -= inertia * s * (0.0 - at_roll);
}

/// The right-hand side of the equations of motion before the solve.
pub struct Assembly {
    pub mass: MatQ,
    pub rhs: VecQ,
    /// Time derivatives of the slip and energy states.
    pub other: [f64; 8 + NE],
}

impl Model {
    pub fn q(s: &State) -> VecQ {
        s.fixed_rows::<NQ>(0).into_owned()
    }
    pub fn v(s: &State) -> VecQ {
        s.fixed_rows::<NQ>(NQ).into_owned()
    }

    /// Mass matrix, generalized forces minus velocity-product terms, slip
    /// and energy rates, and (into `aux`) the quantities of the outputs.
    pub fn assemble(&self, s: &State, u: &Inputs, aux: &mut Aux) -> Assembly {
        let q = Self::q(s);
        let v = Self::v(s);
        let g = self.gravity;
        let pose = Pose::new([q[IROLL], q[IPITCH], q[IYAW]], [v[IROLL], v[IPITCH], v[IYAW]]);
        let x = Vector3::new(q[0], q[1], q[2]);
        let xd = Vector3::new(v[0], v[1], v[2]);
        let mut mass = MatQ::zeros();
        let mut rhs = VecQ::zeros();
        let mut other = [0.0; 8 + NE];
        let mut pe = 0.0;
        let mut spring = 0.0;

        // Sprung point masses.
        for (r, m) in &self.chassis_points {
            let r = Vector3::new(r[0], r[1], r[2]);
            let j = chassis_jac(&pose, &r);
            j.add_mass(*m, &mut mass);
            let b = pose.rddot * r;
            j.add_force(&(Vector3::new(0.0, 0.0, -m * g) - b * *m), &mut rhs);
            pe += m * g * (x + pose.r * r)[2];
        }

        let (syaw, cyaw) = q[IYAW].sin_cos();
        let heading = Vector3::new(cyaw, syaw, 0.0);
        let lateral = Vector3::new(-syaw, cyaw, 0.0);
        let mut p_engine = 0.0;
        let mut p_aero = 0.0;
        let mut p_slip = 0.0;
        let mut p_roll = 0.0;
        let mut p_damp = 0.0;
        let mut p_tdamp = 0.0;
        let mut p_diff = 0.0;
        let mut p_brake = 0.0;
        let mut p_fric = 0.0;
        let mut p_port = 0.0;
        let mut hub_z = [0.0; 4];
        let mut hub_dz = [0.0; 4];

        // Drive torque at the differential carrier.
        let w_c = 0.5 * (v[ispin(2)] + v[ispin(3)]);
        let t_c = u.throttle * powertrain::carrier_torque_max(&self.powertrain, w_c);
        let (t_rl, t_rr) = powertrain::rear_wheel_torques(&self.powertrain, t_c, v[ispin(2)], v[ispin(3)]);
        p_engine += t_c * w_c;
        p_diff += t_rl * v[ispin(2)] + t_rr * v[ispin(3)] - t_c * w_c;
        rhs[ispin(2)] += t_rl;
        rhs[ispin(3)] += t_rr;
        let ci = self.carrier_inertia / 4.0;
        for a in [ispin(2), ispin(3)] {
            for b in [ispin(2), ispin(3)] {
                mass[(a, b)] += ci;
            }
        }

        for (c, cp) in self.corners.iter().enumerate() {
            let th = q[ith(c)];
            let thd = v[ith(c)];
            let (r, r1, r2) = hub_local(cp, th);
            hub_z[c] = r[2];
            hub_dz[c] = r1[2];
            let mut cols = [Vector3::x(), Vector3::y(), Vector3::z(), pose.dr[0] * r, pose.dr[1] * r, pose.dr[2] * r, pose.r * r1];
            let jh = Jac { cols, extra: ith(c) };
            jh.add_mass(cp.unsprung_mass, &mut mass);
            let b = pose.rddot * r + pose.rdot * r1 * (2.0 * thd) + pose.r * r2 * (thd * thd);
            jh.add_force(&(Vector3::new(0.0, 0.0, -cp.unsprung_mass * g) - b * cp.unsprung_mass), &mut rhs);
            let p_hub = x + pose.r * r;
            let v_hub = xd + pose.rdot * r + pose.r * r1 * thd;
            pe += cp.unsprung_mass * g * p_hub[2];

            // Tire: radial spring-damper (no tension), contact forces at the
            // point R_e below the wheel centre, on the wheel.
            let defl = cp.tire_radius - p_hub[2];
            let (fz, fz_spring) = if defl > 0.0 {
                let fs = self.tire_k * defl;
                spring += 0.5 * fs * defl;
                ((fs - self.tire_c * v_hub[2]).max(0.0), fs)
            } else {
                (0.0, 0.0)
            };
            let r_b = pose.r.transpose() * Vector3::new(0.0, 0.0, -cp.rolling_radius);
            for k in 0..3 {
                cols[3 + k] += pose.dr[k] * r_b;
            }
            let jc = Jac { cols, extra: ith(c) };
            let spin = ispin(c);
            let w = v[spin];
            let v_c = v_hub + pose.rdot * r_b - heading * (cp.rolling_radius * w);
            let v_sx = heading.dot(&v_c);
            let v_sy = lateral.dot(&v_c);
            let v_x = heading.dot(&v_hub);
            let kap = s[ikappa(c)];
            let sly = s[islip_y(c)];
            let f = tire::forces(&self.tire, kap, sly, fz, v_sx, v_sy, v_x);
            let fc = heading * f.fx + lateral * f.fy + Vector3::new(0.0, 0.0, fz);
            jc.add_force(&fc, &mut rhs);
            rhs[spin] -= cp.rolling_radius * heading.dot(&fc);
            p_slip += f.fx * v_sx + f.fy * v_sy;
            p_tdamp += (fz - fz_spring) * v_c[2];
            let (dk, dsy) = tire::slip_rates(&self.tire, kap, sly, v_sx, v_sy, v_x);
            other[c] = dk;
            other[4 + c] = dsy;

            // Rolling resistance and brakes on the wheel spin.
            let t_roll = -self.tire.rolling_resistance * fz * cp.rolling_radius * powertrain::smooth_sign(w, self.brakes.smoothing_rad_s);
            let t_brake = powertrain::brake_torque(&self.brakes, cp.front, u.brake, w, kap);
            rhs[spin] += t_roll + t_brake;
            p_roll += t_roll * w;
            p_brake += t_brake * w;
            wheel_spin_inertia(cp.wheel_inertia, spin, &q, &v, &mut mass, &mut rhs);

            // Strut between E (lower wishbone) and F (link end), eqs. (8), (14), (20).
            let link = ilink(c);
            let th_sl = cp.geo.th_sl_se + q[link];
            let l = cp.geo.strut_length(th, th_sl);
            let dl_lw = cp.geo.dl_dth_lw(th, th_sl);
            let dl_sl = cp.geo.dl_dth_sl(th, th_sl);
            let ld = dl_lw * thd + dl_sl * v[link];
            let f_spring = cp.spring_k * (cp.strut_free_length - l);
            let f_damp = -cp.damper_c * ld;
            spring += 0.5 * cp.spring_k * (l - cp.strut_free_length).powi(2);
            rhs[ith(c)] += (f_spring + f_damp) * dl_lw;
            rhs[link] += (f_spring + f_damp) * dl_sl;
            p_damp += f_damp * ld;
            mass[(link, link)] += self.link_inertia;
            match u.links[c] {
                LinkDrive::Locked => {}
                LinkDrive::Torque(t) => {
                    rhs[link] += t;
                    p_port += t * v[link];
                }
                LinkDrive::Unpowered => {
                    // The safe state's back-emf braking, friction and windage,
                    // through the back-driven gearbox; all of it heat.
                    let t = self.safe_state.link_torque(v[link]);
                    rhs[link] += t;
                    p_fric += t * v[link];
                }
            }
            aux.corners[c] = CornerAux {
                strut_force: f_spring + f_damp,
                strut_length: l,
                tire_load: fz,
                fx: f.fx,
                installation_ratio: -dl_lw / r1[2],
                hub_world: [p_hub[0], p_hub[1], p_hub[2]],
            };
        }

        // Anti-roll bars: V = k/2 (z_L - z_R)^2 of the wheel-centre heights.
        for (axle, (l, r)) in [(0, 1), (2, 3)].into_iter().enumerate() {
            let k = self.antiroll[axle];
            let d = hub_z[l] - hub_z[r];
            spring += 0.5 * k * d * d;
            rhs[ith(l)] -= k * d * hub_dz[l];
            rhs[ith(r)] += k * d * hub_dz[r];
        }

        // Aero: drag at its centre of pressure, downforce at the axles.
        let rd = Vector3::new(self.drag_point[0], self.drag_point[1], self.drag_point[2]);
        let vd = xd + pose.rdot * rd;
        let fd = aero::drag(&self.aero, [vd[0], vd[1], vd[2]]);
        let fd = Vector3::new(fd[0], fd[1], fd[2]);
        chassis_jac(&pose, &rd).add_force(&fd, &mut rhs);
        p_aero += fd.dot(&vd);
        let (ff, fr) = aero::downforce(&self.aero, heading.dot(&xd));
        for (pt, f) in self.downforce_points.iter().zip([ff, fr]) {
            let rp = Vector3::new(pt[0], pt[1], pt[2]);
            let vp = xd + pose.rdot * rp;
            let fv = Vector3::new(0.0, 0.0, -f);
            chassis_jac(&pose, &rp).add_force(&fv, &mut rhs);
            p_aero += fv.dot(&vp);
        }

        aux.kinetic = 0.5 * v.dot(&(mass * v));
        aux.potential_gravity = pe;
        aux.spring = spring;
        other[8 + E_ENGINE] = p_engine;
        other[8 + E_AERO] = -p_aero;
        other[8 + E_SLIP] = -p_slip;
        other[8 + E_ROLLING] = -p_roll;
        other[8 + E_DAMPER] = -p_damp;
        other[8 + E_TIRE_DAMPING] = -p_tdamp;
        other[8 + E_DIFF] = -p_diff;
        other[8 + E_BRAKES] = -p_brake;
        other[8 + E_LINK_FRICTION] = -p_fric;
        other[8 + E_LINK_PORT] = p_port;
        Assembly { mass, rhs, other }
    }

    /// Generalized accelerations from an assembly, with locked links frozen.
    pub fn accelerations(&self, a: &Assembly, links: &[LinkDrive; 4]) -> VecQ {
        let mut m = a.mass;
        let mut rhs = a.rhs;
        for (c, d) in links.iter().enumerate() {
            if matches!(d, LinkDrive::Locked) {
                let i = ilink(c);
                for k in 0..NQ {
                    m[(i, k)] = 0.0;
                    m[(k, i)] = 0.0;
                }
                m[(i, i)] = 1.0;
                rhs[i] = 0.0;
            }
        }
        match m.cholesky() {
            Some(ch) => ch.solve(&rhs),
            None => VecQ::from_element(f64::NAN),
        }
    }

    /// ds/dt.
    pub fn derivative(&self, s: &State, u: &Inputs, aux: &mut Aux) -> State {
        let a = self.assemble(s, u, aux);
        let acc = self.accelerations(&a, &u.links);
        let mut d = State::zeros();
        for i in 0..NQ {
            d[i] = s[NQ + i];
            d[NQ + i] = acc[i];
        }
        for (k, o) in a.other.iter().enumerate() {
            d[2 * NQ + k] = *o;
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wheel_spin_terms_are_lagranges_equation() {
        let inertia = 1.3;
        let spin = ispin(2);
        let mut q = VecQ::zeros();
        let mut v = VecQ::zeros();
        q[IROLL] = 0.3;
        q[IPITCH] = -0.2;
        q[IYAW] = 0.7;
        v[IROLL] = 0.9;
        v[IPITCH] = -1.1;
        v[IYAW] = 0.4;
        v[spin] = 35.0;
        let a_of = |q: &VecQ| {
            let mut a = VecQ::zeros();
            a[spin] = 1.0;
            a[IPITCH] = q[IROLL].cos();
            a[IYAW] = q[IPITCH].cos() * q[IROLL].sin();
            a
        };
        let kinetic = |q: &VecQ, v: &VecQ| 0.5 * inertia * a_of(q).dot(v).powi(2);
        let p_of = |q: &VecQ, v: &VecQ| a_of(q) * (inertia * a_of(q).dot(v));
        let h = 1e-6;
        // d/dt (dT/dq') at q'' = 0, minus dT/dq.
        let dp = (p_of(&(q + v * h), &v) - p_of(&(q - v * h), &v)) / (2.0 * h);
        let mut dtdq = VecQ::zeros();
        for k in 0..NQ {
            let mut e = VecQ::zeros();
            e[k] = h;
            dtdq[k] = (kinetic(&(q + e), &v) - kinetic(&(q - e), &v)) / (2.0 * h);
        }
        let expected = -(dp - dtdq);
        let mut mass = MatQ::zeros();
        let mut rhs = VecQ::zeros();
        wheel_spin_inertia(inertia, spin, &q, &v, &mut mass, &mut rhs);
        assert!((rhs - expected).norm() < 1e-6 * expected.norm().max(1.0), "{rhs} vs {expected}");
        let a = a_of(&q);
        assert!((mass - a * a.transpose() * inertia).norm() < 1e-12);
    }

    #[test]
    fn pose_derivatives_are_exact() {
        let a = [0.2, -0.3, 1.1];
        let w = [0.7, 0.5, -0.9];
        let p = Pose::new(a, w);
        let at = |s: f64| mat3(rotation(a[0] + w[0] * s, a[1] + w[1] * s, a[2] + w[2] * s));
        let h = 1e-4;
        let rdot = (at(h) - at(-h)) / (2.0 * h);
        let rddot = (at(h) - at(0.0) * 2.0 + at(-h)) / (h * h);
        assert!((p.rdot - rdot).norm() < 1e-7);
        assert!((p.rddot - rddot).norm() < 1e-5);
        assert!((p.r * p.r.transpose() - Matrix3::identity()).norm() < 1e-14);
        let d1 = (mat3(rotation(a[0], a[1] + h, a[2])) - mat3(rotation(a[0], a[1] - h, a[2]))) / (2.0 * h);
        assert!((p.dr[1] - d1).norm() < 1e-7);
    }
}
