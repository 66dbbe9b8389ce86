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
//! Kinetic energy: the sprung mass is a rigid body (its mass, and its
//! principal inertias about its centre of mass turning at the body rate
//! w = E(angles) angles'); each corner's unsprung mass is a point at the
//! wheel centre; each wheel's spin inertia turns about the chassis y axis at
//! (spin relative to the chassis + chassis pitch rate); link (+ reflected
//! rotor and gearbox) and driveline inertias turn relative to the chassis.
//! Exact Jacobians and velocity-product terms (dual numbers) make the power
//! of every force equal to its generalized force times q', so energy is
//! conserved in continuous time apart from the named inputs and losses.

use crate::dual::Real;
use crate::geometry::{CornerGeometry, HubTable};
use crate::io::LinkDrive;
use crate::safe_state::SafeCircuit;
use crate::{aero, powertrain, tire};
use nalgebra::{Cholesky, Const, Matrix3, Matrix6, SMatrix, SVector, Vector3, Vector6};
use savgs_config::vehicle::{Aero, Brakes, Powertrain, Tire};

pub const NQ: usize = 18;
/// Accumulated energy terms integrated with the state.
pub const NE: usize = 10;
/// Full state: q, q', longitudinal and lateral slip states, energy terms.
pub const NS: usize = 2 * NQ + 8 + NE;

pub type VecQ = SVector<f64, NQ>;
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
    /// The front-view wheel-centre height of the four-bar at th_LW_se [m].
    pub hub_height_se: f64,
    /// The four-bar's wheel-centre path, tabulated for the evaluations.
    pub hub_table: HubTable,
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
    /// Sprung mass [kg] and its principal inertias about its centre of
    /// mass, roll, pitch, yaw [kg m^2].
    pub sprung_mass: f64,
    pub sprung_inertia: Vector3<f64>,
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
    /// Whether the tire touches the road, and the wheel centre's forward
    /// speed [m/s] (what decides whether the low-speed contact damping acts).
    pub loaded: bool,
    pub forward_speed: f64,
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
    rotation_of(roll.sin_cos(), pitch.sin_cos(), yaw.sin_cos())
}

/// [`rotation`] from the (sin, cos) of roll, pitch and yaw.
fn rotation_of<T: Real>((sr, cr): (T, T), (sp, cp): (T, T), (sy, cy): (T, T)) -> [[T; 3]; 3] {
    [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], [-sp, cp * sr, cp * cr]]
}

fn mat3(m: [[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::new(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2])
}

/// [w]x, the cross-product matrix: [w]x r = w x r.
fn skew(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0)
}

/// The chassis rotation R (chassis to world) and the body-frame angular
/// velocity it turns with. With Z-Y-X angles a = (roll, pitch, yaw) the
/// body rate is w = E(a) a', so that dR/dt = R [w]x, dR/da_k = R [E_k]x,
/// and the velocity-product part of d2R/dt2 is R ([w]x^2 + [E' a']x).
pub struct Pose {
    pub r: Matrix3<f64>,
    /// Columns E_k: the body rate per unit rate of roll, pitch, yaw.
    pub e: Matrix3<f64>,
    /// Body-frame angular velocity w = E a' [rad/s].
    pub w: Vector3<f64>,
    /// E' a', the part of dw/dt that is not E a'' [rad/s^2].
    pub w_dot: Vector3<f64>,
    /// sin and cos of roll and pitch.
    pub sr: f64,
    pub cr: f64,
    pub sp: f64,
    pub cp: f64,
}

impl Pose {
    pub fn new(a: [f64; 3], rate: [f64; 3]) -> Pose {
        let (sr, cr) = a[0].sin_cos();
        let (sp, cp) = a[1].sin_cos();
        let (sy, cy) = a[2].sin_cos();
        let r = mat3(rotation_of((sr, cr), (sp, cp), (sy, cy)));
        let e = Matrix3::new(1.0, 0.0, -sp, 0.0, cr, cp * sr, 0.0, -sr, cp * cr);
        let (wr, wp, wy) = (rate[0], rate[1], rate[2]);
        let w = e * Vector3::new(wr, wp, wy);
        let w_dot =
            Vector3::new(-cp * wp * wy, -sr * wr * wp + (cp * cr * wr - sp * sr * wp) * wy, -cr * wr * wp - (sp * cr * wp + cp * sr * wr) * wy);
        Pose { r, e, w, w_dot, sr, cr, sp, cp }
    }

    /// dR/da_k.
    pub fn dr(&self, k: usize) -> Matrix3<f64> {
        self.r * skew(&self.e.column(k).into_owned())
    }

    /// dR/dt.
    pub fn rdot(&self) -> Matrix3<f64> {
        self.r * skew(&self.w)
    }

    /// d2R/dt2 at zero angle accelerations.
    pub fn rddot(&self) -> Matrix3<f64> {
        let s = skew(&self.w);
        self.r * (s * s + skew(&self.w_dot))
    }

    /// Velocity of the chassis-fixed point `p` relative to the chassis origin, world frame.
    fn point_velocity(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.r * self.w.cross(p)
    }
}

/// A state's chassis motion, as the evaluations use it.
struct Frame {
    q: VecQ,
    v: VecQ,
    pose: Pose,
    x: Vector3<f64>,
    xd: Vector3<f64>,
    /// The chassis heading in the ground plane.
    heading: Vector3<f64>,
}

impl Frame {
    fn of(s: &State) -> Frame {
        let q = Model::q(s);
        let v = Model::v(s);
        let pose = Pose::new([q[IROLL], q[IPITCH], q[IYAW]], [v[IROLL], v[IPITCH], v[IYAW]]);
        let (syaw, cyaw) = q[IYAW].sin_cos();
        Frame { pose, x: Vector3::new(q[0], q[1], q[2]), xd: Vector3::new(v[0], v[1], v[2]), heading: Vector3::new(cyaw, syaw, 0.0), q, v }
    }
}

/// One wheel centre's kinematics (see `Model::hub_motion`).
struct HubMotion {
    r: Vector3<f64>,
    r1: Vector3<f64>,
    p_hub: Vector3<f64>,
    v_hub: Vector3<f64>,
}

/// The mass matrix in the structure the model gives it. The chassis
/// coordinates (x, y, z, roll, pitch, yaw) form a dense block; each
/// wishbone angle and each wheel spin couples to the chassis alone (the
/// two rear spins also to each other, through the differential carrier's
/// inertia); each link only to itself (its inertia turns relative to the
/// chassis about the link axis). The full 18 x 18 matrix is never formed:
/// the solve eliminates the corner coordinates onto the chassis block
/// (a Schur complement) and factors only that 6 x 6 block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassMatrix {
    pub chassis: Matrix6<f64>,
    /// Wishbone angle c: its column in the chassis rows, and its diagonal entry.
    pub th_col: [Vector6<f64>; 4],
    pub th_diag: [f64; 4],
    /// Wheel spin c: its column in the chassis rows, and its diagonal entry.
    pub spin_col: [Vector6<f64>; 4],
    pub spin_diag: [f64; 4],
    /// The entry between the two rear spins.
    pub rear_spin_cross: f64,
    /// Each link's inertia, with the reflected rotor and gearbox.
    pub link: f64,
}

fn chassis_part(v: &VecQ) -> Vector6<f64> {
    Vector6::new(v[0], v[1], v[2], v[3], v[4], v[5])
}

impl MassMatrix {
    /// M v.
    pub fn mul(&self, v: &VecQ) -> VecQ {
        let vc = chassis_part(v);
        let mut out = VecQ::zeros();
        let mut c = self.chassis * vc;
        for k in 0..4 {
            c += self.th_col[k] * v[ith(k)] + self.spin_col[k] * v[ispin(k)];
            out[ith(k)] = self.th_col[k].dot(&vc) + self.th_diag[k] * v[ith(k)];
            out[ispin(k)] = self.spin_col[k].dot(&vc) + self.spin_diag[k] * v[ispin(k)];
            out[ilink(k)] = self.link * v[ilink(k)];
        }
        out[ispin(2)] += self.rear_spin_cross * v[ispin(3)];
        out[ispin(3)] += self.rear_spin_cross * v[ispin(2)];
        for i in 0..6 {
            out[i] = c[i];
        }
        out
    }

    /// The dense matrix (tests and diagnostics).
    pub fn dense(&self) -> SMatrix<f64, NQ, NQ> {
        let mut m = SMatrix::<f64, NQ, NQ>::zeros();
        for i in 0..NQ {
            let mut e = VecQ::zeros();
            e[i] = 1.0;
            m.set_column(i, &self.mul(&e));
        }
        m
    }

    /// Factors the matrix with the links in `locked` held (their rows and
    /// columns removed, their accelerations zero). None if it is not
    /// positive definite.
    pub fn factor(&self, locked: [bool; 4]) -> Option<Factored> {
        let mut s = self.chassis;
        for k in 0..4 {
            s -= self.th_col[k] * self.th_col[k].transpose() / self.th_diag[k];
        }
        for k in 0..2 {
            s -= self.spin_col[k] * self.spin_col[k].transpose() / self.spin_diag[k];
        }
        // The rear pair: D = [[d2, x], [x, d3]], S -= B D^-1 B^T.
        let (d2, d3, x) = (self.spin_diag[2], self.spin_diag[3], self.rear_spin_cross);
        let det = d2 * d3 - x * x;
        if !(det > 0.0 && self.th_diag.iter().chain(&self.spin_diag[..2]).all(|d| *d > 0.0) && self.link > 0.0) {
            return None;
        }
        let rear_inv = [d3 / det, -x / det, d2 / det];
        let (b2, b3) = (self.spin_col[2], self.spin_col[3]);
        s -= (b2 * b2.transpose()) * rear_inv[0] + (b2 * b3.transpose() + b3 * b2.transpose()) * rear_inv[1] + (b3 * b3.transpose()) * rear_inv[2];
        let chassis = s.cholesky()?;
        Some(Factored { m: *self, chassis, rear_inv, locked })
    }
}

/// A factored [`MassMatrix`], for solves.
#[derive(Debug, Clone)]
pub struct Factored {
    m: MassMatrix,
    chassis: Cholesky<f64, Const<6>>,
    rear_inv: [f64; 3],
    locked: [bool; 4],
}

impl Factored {
    /// M^-1 rhs (the locked links' entries zero).
    pub fn solve(&self, rhs: &VecQ) -> VecQ {
        let m = &self.m;
        let mut rc = chassis_part(rhs);
        for k in 0..4 {
            rc -= m.th_col[k] * (rhs[ith(k)] / m.th_diag[k]);
        }
        for k in 0..2 {
            rc -= m.spin_col[k] * (rhs[ispin(k)] / m.spin_diag[k]);
        }
        let (r2, r3) = (rhs[ispin(2)], rhs[ispin(3)]);
        let (y2, y3) = (self.rear_inv[0] * r2 + self.rear_inv[1] * r3, self.rear_inv[1] * r2 + self.rear_inv[2] * r3);
        rc -= m.spin_col[2] * y2 + m.spin_col[3] * y3;
        let ac = self.chassis.solve(&rc);
        let mut a = VecQ::zeros();
        for i in 0..6 {
            a[i] = ac[i];
        }
        for k in 0..4 {
            a[ith(k)] = (rhs[ith(k)] - m.th_col[k].dot(&ac)) / m.th_diag[k];
            a[ilink(k)] = if self.locked[k] { 0.0 } else { rhs[ilink(k)] / m.link };
        }
        for k in 0..2 {
            a[ispin(k)] = (rhs[ispin(k)] - m.spin_col[k].dot(&ac)) / m.spin_diag[k];
        }
        let (e2, e3) = (r2 - m.spin_col[2].dot(&ac), r3 - m.spin_col[3].dot(&ac));
        a[ispin(2)] = self.rear_inv[0] * e2 + self.rear_inv[1] * e3;
        a[ispin(3)] = self.rear_inv[1] * e2 + self.rear_inv[2] * e3;
        a
    }
}

/// Adds a point mass `m` at chassis-frame position `p` that also moves with
/// one wishbone angle (`dp` = dp/dth, chassis frame) to the mass matrix.
/// Its world Jacobian is [I3 | R [E_k]x p ... | R dp]; the products follow
/// with R^T R = I: translation-rotation -m R [p]x E, rotation-rotation
/// m E^T (|p|^2 I - p p^T) E, translation-th m R dp, rotation-th
/// m E^T (p x dp), th-th m |dp|^2.
fn add_hub_mass(pose: &Pose, m: f64, p: &Vector3<f64>, dp: &Vector3<f64>, th: usize, mm: &mut MassMatrix) {
    let c = th - ith(0);
    let tr = -(pose.r * skew(p) * pose.e) * m;
    let inertia = (Matrix3::identity() * p.norm_squared() - p * p.transpose()) * m;
    let rr = pose.e.transpose() * inertia * pose.e;
    for i in 0..3 {
        mm.chassis[(i, i)] += m;
        for j in 0..3 {
            mm.chassis[(i, 3 + j)] += tr[(i, j)];
            mm.chassis[(3 + j, i)] += tr[(i, j)];
            mm.chassis[(3 + i, 3 + j)] += rr[(i, j)];
        }
    }
    let t = pose.r * dp * m;
    let rot = pose.e.transpose() * p.cross(dp) * m;
    mm.th_col[c] += Vector6::new(t[0], t[1], t[2], rot[0], rot[1], rot[2]);
    mm.th_diag[c] += m * dp.norm_squared();
}

/// Adds the generalized force of a world force `f` acting at the
/// chassis-frame point `p` of a body that moves with the chassis (and with
/// wishbone angle `th`, `dp` = dp/dth, when given): f on the translation,
/// E^T (p x R^T f) on the angles, dp . R^T f on th.
fn add_point_force(pose: &Pose, f: &Vector3<f64>, p: &Vector3<f64>, th: Option<(usize, &Vector3<f64>)>, rhs: &mut VecQ) {
    let fb = pose.r.transpose() * f;
    let tq = pose.e.transpose() * p.cross(&fb);
    for i in 0..3 {
        rhs[i] += f[i];
        rhs[3 + i] += tq[i];
    }
    if let Some((i, dp)) = th {
        rhs[i] += dp.dot(&fb);
    }
}

/// Chassis-frame wheel centre of corner `c` and its first and second
/// derivatives with respect to th_LW.
pub fn hub_local(cp: &CornerParams, th: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let (h, d1, d2) = cp.hub_table.eval(th);
    let z0 = cp.hub_height_se;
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
fn wheel_spin_inertia(inertia: f64, c: usize, pose: &Pose, v: &VecQ, mass: &mut MassMatrix, rhs: &mut VecQ) {
    let spin = ispin(c);
    let (sr, cr, sp, cp) = (pose.sr, pose.cr, pose.sp, pose.cp);
    let (wr, wp, wy) = (v[IROLL], v[IPITCH], v[IYAW]);
    let a = [cr, cp * sr];
    let a_dot = [-sr * wr, cp * cr * wr - sp * sr * wp];
    // A^T q' on (roll, pitch).
    let at_roll = -sr * wp + cp * cr * wy;
    let at_pitch = -sp * sr * wy;
    let s = v[spin] + a[0] * wp + a[1] * wy;
    let adq = a_dot[0] * wp + a_dot[1] * wy;
    mass.spin_diag[c] += inertia;
    for i in 0..2 {
        mass.spin_col[c][IPITCH + i] += inertia * a[i];
        for j in 0..2 {
            mass.chassis[(IPITCH + i, IPITCH + j)] += inertia * a[i] * a[j];
        }
        rhs[IPITCH + i] -= inertia * a[i] * adq;
    }
    rhs[spin] -= inertia * adq;
    rhs[IPITCH] -= inertia * s * (a_dot[0] - at_pitch);
    rhs[IYAW] -= inertia * s * a_dot[1];
    rhs[IROLL] -= inertia * s * (0.0 - at_roll);
}

/// Which stiff dissipative terms an evaluation leaves out, for the plant's
/// step to apply them implicitly (see `Plant::step`): the brake torque of
/// each wheel near rest (in or near its fade band), and the tire's
/// low-speed contact damping. Outputs evaluate every term at the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StiffTerms {
    pub implicit_brakes: [bool; 4],
    pub implicit_contact: bool,
}

impl StiffTerms {
    /// Every term in the evaluation.
    pub const INCLUDED: StiffTerms = StiffTerms { implicit_brakes: [false; 4], implicit_contact: false };
}

/// A damper on one slip direction of one tire's contact: the slip speed is
/// `row . q'`, the force along it -rate * slip speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactDamper {
    /// The Jacobian row of the slip speed; also the generalized force of a
    /// unit force along the direction (virtual power).
    pub row: VecQ,
    /// Damping rate [N s/m], zero above the tire's low speed.
    pub rate: f64,
}

/// The right-hand side of the equations of motion before the solve.
#[derive(Debug, Clone)]
pub struct Assembly {
    pub mass: MassMatrix,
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

    /// Whether the tire's low-speed contact damping acts on some tire at
    /// state `s` (a loaded tire whose wheel centre moves forward slower than
    /// the tire's low speed). [`Model::contact_damping_acts_in`] gives the
    /// same answer from an evaluation's [`Aux`] at that state.
    pub fn contact_damping_acts(&self, s: &State) -> bool {
        let f = Frame::of(s);
        (0..4).any(|c| {
            let h = self.hub_motion(&f, c);
            h.p_hub[2] < self.corners[c].tire_radius && f.heading.dot(&h.v_hub).abs() < self.tire.low_speed_mps
        })
    }

    /// Corner `c`'s wheel centre in the frame `f`: chassis-frame position
    /// and its derivative in th_LW, world position and velocity (as
    /// [`Model::assemble`] computes them).
    fn hub_motion(&self, f: &Frame, c: usize) -> HubMotion {
        let (r, r1, _) = hub_local(&self.corners[c], f.q[ith(c)]);
        HubMotion { r, r1, p_hub: f.x + f.pose.r * r, v_hub: f.xd + f.pose.point_velocity(&r) + f.pose.r * r1 * f.v[ith(c)] }
    }

    /// [`Model::contact_damping_acts`] from the [`Aux`] an evaluation left
    /// at the same coordinates and velocities.
    pub fn contact_damping_acts_in(&self, aux: &Aux) -> bool {
        aux.corners.iter().any(|c| c.loaded && c.forward_speed.abs() < self.tire.low_speed_mps)
    }

    /// What the implicit sub-steps need at state `s`: the mass matrix and
    /// the low-speed contact dampers, longitudinal and lateral per tire
    /// (indices 2c and 2c + 1), with the same kinematics as [`Model::assemble`].
    pub fn implicit_terms(&self, s: &State) -> (MassMatrix, [ContactDamper; 8]) {
        let f = Frame::of(s);
        let (pose, heading) = (&f.pose, f.heading);
        let lateral = Vector3::new(-heading[1], heading[0], 0.0);
        let mut mass = self.mass_base(pose);
        let mut dampers = [ContactDamper { row: VecQ::zeros(), rate: 0.0 }; 8];
        for (c, cp) in self.corners.iter().enumerate() {
            let HubMotion { r, r1, p_hub, v_hub } = self.hub_motion(&f, c);
            add_hub_mass(pose, cp.unsprung_mass, &r, &r1, ith(c), &mut mass);
            wheel_spin_inertia(cp.wheel_inertia, c, pose, &VecQ::zeros(), &mut mass, &mut VecQ::zeros());
            let defl = cp.tire_radius - p_hub[2];
            let fz = if defl > 0.0 { (self.tire_k * defl - self.tire_c * v_hub[2]).max(0.0) } else { 0.0 };
            let rate = tire::contact_damping(&self.tire, fz, heading.dot(&v_hub));
            if rate == 0.0 {
                continue;
            }
            let p = r + pose.r.transpose() * Vector3::new(0.0, 0.0, -cp.rolling_radius);
            for (k, dir) in [heading, lateral].iter().enumerate() {
                let mut row = VecQ::zeros();
                add_point_force(pose, dir, &p, Some((ith(c), &r1)), &mut row);
                row[ispin(c)] -= cp.rolling_radius * heading.dot(dir);
                dampers[2 * c + k] = ContactDamper { row, rate };
            }
        }
        (mass, dampers)
    }

    /// The sprung body (mass and principal inertias about its centre of
    /// mass: T = m/2 |x'|^2 + 1/2 w^T I w), the carrier and the links.
    fn mass_base(&self, pose: &Pose) -> MassMatrix {
        let mut chassis = Matrix6::zeros();
        let rot = pose.e.transpose() * Matrix3::from_diagonal(&self.sprung_inertia) * pose.e;
        for i in 0..3 {
            chassis[(i, i)] = self.sprung_mass;
            for j in 0..3 {
                chassis[(3 + i, 3 + j)] = rot[(i, j)];
            }
        }
        let ci = self.carrier_inertia / 4.0;
        MassMatrix {
            chassis,
            th_col: [Vector6::zeros(); 4],
            th_diag: [0.0; 4],
            spin_col: [Vector6::zeros(); 4],
            spin_diag: [0.0, 0.0, ci, ci],
            rear_spin_cross: ci,
            link: self.link_inertia,
        }
    }

    /// Mass matrix, generalized forces minus velocity-product terms, slip
    /// and energy rates, and (into `aux`) the quantities of the outputs:
    /// [`Model::assemble_state`], then [`Model::add_inputs`].
    pub fn assemble(&self, s: &State, u: &Inputs, stiff: StiffTerms, aux: &mut Aux) -> Assembly {
        let mut a = self.assemble_state(s, stiff.implicit_contact, aux);
        self.add_inputs(s, u, stiff.implicit_brakes, &mut a);
        a
    }

    /// The terms of the driver's and the drives' inputs, added to an
    /// assembly of the state `s`: the engine's torque through the
    /// differential, each brake not taken implicitly (`implicit_brakes`),
    /// and each link's drive (a torque, or the safe state's braking when
    /// unpowered), with their powers. Everything else depends on the state
    /// alone, so one [`Model::assemble_state`] serves any inputs.
    pub fn add_inputs(&self, s: &State, u: &Inputs, implicit_brakes: [bool; 4], a: &mut Assembly) {
        let v = Self::v(s);
        let rhs = &mut a.rhs;
        // Drive torque at the differential carrier.
        let w_c = 0.5 * (v[ispin(2)] + v[ispin(3)]);
        let t_c = u.throttle * powertrain::carrier_torque_max(&self.powertrain, w_c);
        let (t_rl, t_rr) = powertrain::rear_wheel_torques(&self.powertrain, t_c, v[ispin(2)], v[ispin(3)]);
        let p_engine = t_c * w_c;
        let p_diff = t_rl * v[ispin(2)] + t_rr * v[ispin(3)] - t_c * w_c;
        rhs[ispin(2)] += t_rl;
        rhs[ispin(3)] += t_rr;
        let mut p_brake = 0.0;
        let mut p_fric = 0.0;
        let mut p_port = 0.0;
        for (c, cp) in self.corners.iter().enumerate() {
            let spin = ispin(c);
            let w = v[spin];
            if !implicit_brakes[c] {
                let t_brake = powertrain::brake_torque(&self.brakes, cp.front, u.brake, w, s[ikappa(c)]);
                rhs[spin] += t_brake;
                p_brake += t_brake * w;
            }
            let link = ilink(c);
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
        }
        a.other[8 + E_ENGINE] = p_engine;
        a.other[8 + E_DIFF] = -p_diff;
        a.other[8 + E_BRAKES] = -p_brake;
        a.other[8 + E_LINK_FRICTION] = -p_fric;
        a.other[8 + E_LINK_PORT] = p_port;
    }

    /// The part of [`Model::assemble`] that depends on the state alone
    /// (the inputs' terms are zero; `implicit_contact` leaves the tire's
    /// low-speed contact damping out, see [`StiffTerms`]).
    pub fn assemble_state(&self, s: &State, implicit_contact: bool, aux: &mut Aux) -> Assembly {
        let q = Self::q(s);
        let v = Self::v(s);
        let g = self.gravity;
        let pose = Pose::new([q[IROLL], q[IPITCH], q[IYAW]], [v[IROLL], v[IPITCH], v[IYAW]]);
        let x = Vector3::new(q[0], q[1], q[2]);
        let xd = Vector3::new(v[0], v[1], v[2]);
        let mut mass = self.mass_base(&pose);
        let mut rhs = VecQ::zeros();
        let mut other = [0.0; 8 + NE];
        let mut spring = 0.0;
        // Gravity in the chassis frame.
        let g_body = Vector3::new(pose.r[(2, 0)], pose.r[(2, 1)], pose.r[(2, 2)]) * -g;

        // The sprung body: gravity at its centre of mass, and Euler's
        // velocity-product term -E^T (I E' a' + w x I w).
        let iw = self.sprung_inertia.component_mul(&pose.w);
        let euler = self.sprung_inertia.component_mul(&pose.w_dot) + pose.w.cross(&iw);
        let tq = pose.e.transpose() * euler;
        rhs[IZ] -= self.sprung_mass * g;
        for i in 0..3 {
            rhs[3 + i] -= tq[i];
        }
        let mut pe = self.sprung_mass * g * x[2];

        let (syaw, cyaw) = q[IYAW].sin_cos();
        let heading = Vector3::new(cyaw, syaw, 0.0);
        let lateral = Vector3::new(-syaw, cyaw, 0.0);
        let mut p_aero = 0.0;
        let mut p_slip = 0.0;
        let mut p_roll = 0.0;
        let mut p_damp = 0.0;
        let mut p_tdamp = 0.0;
        let mut hub_z = [0.0; 4];
        let mut hub_dz = [0.0; 4];

        for (c, cp) in self.corners.iter().enumerate() {
            let th = q[ith(c)];
            let thd = v[ith(c)];
            let (r, r1, r2) = hub_local(cp, th);
            hub_z[c] = r[2];
            hub_dz[c] = r1[2];
            add_hub_mass(&pose, cp.unsprung_mass, &r, &r1, ith(c), &mut mass);
            // Velocity-product acceleration of the hub, chassis frame:
            // w x (w x r) + (E' a') x r + 2 th' w x r1 + th'^2 r2.
            let b = pose.w.cross(&pose.w.cross(&r)) + pose.w_dot.cross(&r) + pose.w.cross(&r1) * (2.0 * thd) + r2 * (thd * thd);
            let f_hub = pose.r * ((g_body - b) * cp.unsprung_mass);
            add_point_force(&pose, &f_hub, &r, Some((ith(c), &r1)), &mut rhs);
            let p_hub = x + pose.r * r;
            let v_hub = xd + pose.point_velocity(&r) + pose.r * r1 * thd;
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
            let spin = ispin(c);
            let w = v[spin];
            let v_c = v_hub + pose.point_velocity(&r_b) - heading * (cp.rolling_radius * w);
            let v_sx = heading.dot(&v_c);
            let v_sy = lateral.dot(&v_c);
            let v_x = heading.dot(&v_hub);
            let kap = s[ikappa(c)];
            let sly = s[islip_y(c)];
            let f = if implicit_contact {
                tire::forces_undamped(&self.tire, kap, sly, fz, v_x)
            } else {
                tire::forces(&self.tire, kap, sly, fz, v_sx, v_sy, v_x)
            };
            let fc = heading * f.fx + lateral * f.fy + Vector3::new(0.0, 0.0, fz);
            add_point_force(&pose, &fc, &(r + r_b), Some((ith(c), &r1)), &mut rhs);
            rhs[spin] -= cp.rolling_radius * heading.dot(&fc);
            p_slip += f.fx * v_sx + f.fy * v_sy;
            p_tdamp += (fz - fz_spring) * v_c[2];
            let (dk, dsy) = tire::slip_rates(&self.tire, kap, sly, v_sx, v_sy, v_x);
            other[c] = dk;
            other[4 + c] = dsy;

            // Rolling resistance on the wheel spin (the brakes are inputs).
            let t_roll = -self.tire.rolling_resistance * fz * cp.rolling_radius * powertrain::smooth_sign(w, self.brakes.smoothing_rad_s);
            rhs[spin] += t_roll;
            p_roll += t_roll * w;
            wheel_spin_inertia(cp.wheel_inertia, c, &pose, &v, &mut mass, &mut rhs);

            // Strut between E (lower wishbone) and F (link end), eqs. (8), (14), (20).
            let link = ilink(c);
            let th_sl = cp.geo.th_sl_se + q[link];
            let st = cp.geo.strut(th, th_sl);
            let (l, dl_lw, dl_sl) = (st.length, st.dl_dth_lw, st.dl_dth_sl);
            let ld = dl_lw * thd + dl_sl * v[link];
            let f_spring = cp.spring_k * (cp.strut_free_length - l);
            let f_damp = -cp.damper_c * ld;
            spring += 0.5 * cp.spring_k * (l - cp.strut_free_length).powi(2);
            rhs[ith(c)] += (f_spring + f_damp) * dl_lw;
            rhs[link] += (f_spring + f_damp) * dl_sl;
            p_damp += f_damp * ld;
            aux.corners[c] = CornerAux {
                strut_force: f_spring + f_damp,
                strut_length: l,
                tire_load: fz,
                fx: f.fx,
                installation_ratio: -dl_lw / r1[2],
                hub_world: [p_hub[0], p_hub[1], p_hub[2]],
                loaded: defl > 0.0,
                forward_speed: v_x,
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
        let vd = xd + pose.point_velocity(&rd);
        let fd = aero::drag(&self.aero, [vd[0], vd[1], vd[2]]);
        let fd = Vector3::new(fd[0], fd[1], fd[2]);
        add_point_force(&pose, &fd, &rd, None, &mut rhs);
        p_aero += fd.dot(&vd);
        let (ff, fr) = aero::downforce(&self.aero, heading.dot(&xd));
        for (pt, f) in self.downforce_points.iter().zip([ff, fr]) {
            let rp = Vector3::new(pt[0], pt[1], pt[2]);
            let vp = xd + pose.point_velocity(&rp);
            let fv = Vector3::new(0.0, 0.0, -f);
            add_point_force(&pose, &fv, &rp, None, &mut rhs);
            p_aero += fv.dot(&vp);
        }

        aux.kinetic = 0.5 * v.dot(&mass.mul(&v));
        aux.potential_gravity = pe;
        aux.spring = spring;
        other[8 + E_AERO] = -p_aero;
        other[8 + E_SLIP] = -p_slip;
        other[8 + E_ROLLING] = -p_roll;
        other[8 + E_DAMPER] = -p_damp;
        other[8 + E_TIRE_DAMPING] = -p_tdamp;
        Assembly { mass, rhs, other }
    }

    /// Generalized accelerations from an assembly, with locked links frozen.
    pub fn accelerations(&self, a: &Assembly, links: &[LinkDrive; 4]) -> VecQ {
        solve_or_nan(a.mass.factor(locked(links)).as_ref(), &a.rhs)
    }

    /// ds/dt.
    pub fn derivative(&self, s: &State, u: &Inputs, stiff: StiffTerms, aux: &mut Aux) -> State {
        let a = self.assemble(s, u, stiff, aux);
        Self::derivative_of(s, &a, self.accelerations(&a, &u.links))
    }

    /// ds/dt at `s` from its assembly `a` and the accelerations `acc` it gives.
    pub fn derivative_of(s: &State, a: &Assembly, acc: VecQ) -> State {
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

/// M^-1 rhs with the factored mass matrix `f`; NaN where it could not be
/// factored (not positive definite), so that the step's output says so.
pub fn solve_or_nan(f: Option<&Factored>, rhs: &VecQ) -> VecQ {
    f.map_or(VecQ::from_element(f64::NAN), |f| f.solve(rhs))
}

/// Which links are locked.
pub fn locked(links: &[LinkDrive; 4]) -> [bool; 4] {
    links.map(|d| matches!(d, LinkDrive::Locked))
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
        let pose = Pose::new([q[IROLL], q[IPITCH], q[IYAW]], [v[IROLL], v[IPITCH], v[IYAW]]);
        let mut mass = MassMatrix {
            chassis: Matrix6::zeros(),
            th_col: [Vector6::zeros(); 4],
            th_diag: [0.0; 4],
            spin_col: [Vector6::zeros(); 4],
            spin_diag: [0.0; 4],
            rear_spin_cross: 0.0,
            link: 0.0,
        };
        let mut rhs = VecQ::zeros();
        wheel_spin_inertia(inertia, 2, &pose, &v, &mut mass, &mut rhs);
        assert!((rhs - expected).norm() < 1e-6 * expected.norm().max(1.0), "{rhs} vs {expected}");
        let a = a_of(&q);
        assert!((mass.dense() - a * a.transpose() * inertia).norm() < 1e-12);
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
        assert!((p.rdot() - rdot).norm() < 1e-7);
        assert!((p.rddot() - rddot).norm() < 1e-5);
        assert!((p.r * p.r.transpose() - Matrix3::identity()).norm() < 1e-14);
        let d1 = (mat3(rotation(a[0], a[1] + h, a[2])) - mat3(rotation(a[0], a[1] - h, a[2]))) / (2.0 * h);
        assert!((p.dr(1) - d1).norm() < 1e-7);
        for k in [0, 2] {
            let mut ap = a;
            ap[k] += h;
            let mut am = a;
            am[k] -= h;
            let dk = (mat3(rotation(ap[0], ap[1], ap[2])) - mat3(rotation(am[0], am[1], am[2]))) / (2.0 * h);
            assert!((p.dr(k) - dk).norm() < 1e-7, "dR/da_{k}");
        }
    }
}
