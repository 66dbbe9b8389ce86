//! The shipped preset and a test bench for the link: a pure inertia
//! J_link_eff = J_link + (J_rotor + J_gearbox) G^2 (the plant carries the
//! reflected rotor, not the drive), a torsional spring and an optional
//! external torque, integrated by RK4 with the drive's torque held over
//! each actuator period.

use savgs_config::maneuver::ActuatorEnvelope;
use savgs_config::Preset;
use savgs_drive::{DriveInput, DriveOutput};
use std::path::Path;

pub fn preset() -> Preset {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/presets/sports-car");
    Preset::load(&dir).expect("shipped preset loads")
}

pub fn j_link_eff(p: &Preset) -> f64 {
    let a = &p.actuator;
    a.link_inertia_kgm2 + (a.rotor_inertia_kgm2 + a.gearbox_inertia_kgm2) * a.gear_ratio * a.gear_ratio
}

#[derive(Debug, Clone, Copy)]
pub struct Bench {
    pub j: f64,
    /// Spring stiffness towards theta = 0 [N m/rad].
    pub k: f64,
    /// External torque on the link [N m].
    pub ext: f64,
    pub theta: f64,
    pub omega: f64,
    /// The torque held over the last period (for the reported acceleration).
    pub torque: f64,
    /// Work the bench received from the drive: held torque x angle moved [J].
    pub port_work_j: f64,
}

impl Bench {
    pub fn new(p: &Preset, k: f64) -> Bench {
        Bench { j: j_link_eff(p), k, ext: 0.0, theta: 0.0, omega: 0.0, torque: 0.0, port_work_j: 0.0 }
    }

    fn accel(&self, theta: f64, torque: f64) -> f64 {
        (torque + self.ext - self.k * theta) / self.j
    }

    pub fn input(&self, reference: Option<f64>, ax_mps2: f64, envelope: ActuatorEnvelope) -> DriveInput {
        DriveInput {
            link_angle_rad: self.theta,
            link_speed_rad_s: self.omega,
            link_accel_rad_s2: self.accel(self.theta, self.torque),
            reference_rad: reference,
            ax_mps2,
            envelope,
        }
    }

    /// Holds `out.period.link_torque_nm` for `dt`.
    pub fn advance(&mut self, out: &DriveOutput, dt: f64) {
        let t = out.period.link_torque_nm;
        let n = 10;
        let h = dt / n as f64;
        let theta0 = self.theta;
        for _ in 0..n {
            let (x, v) = (self.theta, self.omega);
            let (k1x, k1v) = (v, self.accel(x, t));
            let (k2x, k2v) = (v + 0.5 * h * k1v, self.accel(x + 0.5 * h * k1x, t));
            let (k3x, k3v) = (v + 0.5 * h * k2v, self.accel(x + 0.5 * h * k2x, t));
            let (k4x, k4v) = (v + h * k3v, self.accel(x + h * k3x, t));
            self.theta += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            self.omega += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        self.torque = t;
        self.port_work_j += t * (self.theta - theta0);
    }
}

/// A deterministic 64-bit LCG (Knuth's MMIX constants) -> uniform [0, 1).
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}
