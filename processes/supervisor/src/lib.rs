//! The supervisory pitch controller (paper Fig. 10): for each corner, block A
//! (eq. 21b), the blend f of eq. (21a) and Sat A. A pure library: no I/O, no
//! clock; time enters only as the fixed period `dt_s`.

mod blend;

pub use blend::blend;

use savgs_config::control;
use savgs_config::Corner;

/// What the supervisor reads from one plant sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SupervisorInput {
    /// Pitch angle Psi, positive nose-up [rad].
    pub pitch_rad: f64,
    /// Pitch rate dPsi/dt, positive nose-up [rad/s].
    pub pitch_rate_rad_s: f64,
    /// Longitudinal acceleration of the car [m/s^2].
    pub ax_mps2: f64,
    /// Measured link rotation theta of each corner [rad].
    pub link_angle_rad: [f64; 4],
}

/// The references for the four drives, with the two terms they add up from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SupervisorOutput {
    /// theta* = Sat_A(f + delta theta*) [rad].
    pub reference_rad: [f64; 4],
    /// f of eq. (21a) [rad].
    pub blend_rad: [f64; 4],
    /// delta theta* of eq. (21b), with the axle's sign [rad].
    pub delta_rad: [f64; 4],
}

/// Block A for one axle: a PID on the pitch error Psi* - Psi.
#[derive(Debug, Clone, Copy)]
struct PitchPid {
    gains: control::PitchGains,
    integral: f64,
}

impl PitchPid {
    /// Eq. (21b), with the integral term of Table III's [Kp, Ki, Kd] (Ki = 0
    /// in the paper): delta = Kp e + Ki int(e) + Kd de/dt, e = Psi* - Psi.
    /// Psi* is constant, so de/dt = -dPsi/dt: the measured pitch rate, not a
    /// differentiated angle.
    fn step(&mut self, error: f64, error_rate: f64, dt: f64) -> f64 {
        self.integral += error * dt;
        self.gains.kp * error + self.gains.ki * self.integral + self.gains.kd * error_rate
    }
}

pub struct Supervisor {
    config: control::Supervisor,
    /// theta_off of eq. (21a) [rad]: the configured offset, or 0 without.
    theta_off: f64,
    front: PitchPid,
    rear: PitchPid,
    dt_s: f64,
    /// The low-passed a_x the blend reads [m/s^2] (`None` before the first
    /// sample: the filter starts at the first reading, not at zero).
    ax_filtered: Option<f64>,
}

impl Supervisor {
    /// `offset` selects the `savgs-offset` case (theta_off from the config)
    /// or the `savgs` case (theta_off = 0). `dt_s` is the actuator period.
    pub fn new(config: &control::Supervisor, offset: bool, dt_s: f64) -> Supervisor {
        Supervisor {
            config: config.clone(),
            theta_off: if offset { config.theta_offset_rad } else { 0.0 },
            front: PitchPid { gains: config.front, integral: 0.0 },
            rear: PitchPid { gains: config.rear, integral: 0.0 },
            dt_s,
            ax_filtered: None,
        }
    }

    /// One period: the reference of every corner from one plant sample.
    ///
    /// Axle signs: the links can only add strut force, and a nose-down error
    /// (Psi* - Psi > 0) must raise the front and lower the rear. So the front
    /// takes +delta and the rear -delta of its own block A.
    pub fn step(&mut self, input: &SupervisorInput) -> SupervisorOutput {
        let error = self.config.pitch_reference_rad - input.pitch_rad;
        let error_rate = -input.pitch_rate_rad_s;
        let delta_front = self.front.step(error, error_rate, self.dt_s);
        let delta_rear = -self.rear.step(error, error_rate, self.dt_s);
        let ax = self.filter_ax(input.ax_mps2);
        let ax = if self.config.blend_uses_abs_ax { ax.abs() } else { ax };
        let mut out = SupervisorOutput::default();
        for corner in Corner::ALL {
            let i = corner as usize;
            let theta = input.link_angle_rad[i];
            let f = blend(theta, self.theta_off, ax, self.config.ax_th1_s2_per_m, self.config.ax_th2_mps2);
            let delta = if corner.is_front() { delta_front } else { delta_rear };
            out.blend_rad[i] = f;
            out.delta_rad[i] = delta;
            // Sat A.
            out.reference_rad[i] = (f + delta).clamp(0.0, self.config.theta_max_rad);
        }
        out
    }

    /// The a_x the blend of eq. (21a) reads: the measurement itself, or
    /// with `ax_filter_ms` > 0 its first-order low-pass, discretised
    /// exactly for a zero-order-hold input (x += (1 - e^(-dt/tau)) (u - x)).
    fn filter_ax(&mut self, ax: f64) -> f64 {
        let tau = self.config.ax_filter_s;
        if tau <= 0.0 {
            return ax;
        }
        let x = match self.ax_filtered {
            None => ax,
            Some(x) => x + (1.0 - (-self.dt_s / tau).exp()) * (ax - x),
        };
        self.ax_filtered = Some(x);
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> control::Supervisor {
        control::Supervisor {
            front: control::PitchGains { kp: 70.0, ki: 0.0, kd: 14.0 },
            rear: control::PitchGains { kp: 400.0, ki: 0.0, kd: 80.0 },
            pitch_reference_rad: 0.0,
            theta_offset_rad: 90f64.to_radians(),
            theta_max_rad: 170f64.to_radians(),
            ax_th1_s2_per_m: 3.0,
            ax_th2_mps2: 1.5,
            blend_uses_abs_ax: true,
            ax_filter_s: 0.0,
        }
    }

    #[test]
    fn nose_up_error_lowers_front_and_raises_rear() {
        let mut s = Supervisor::new(&config(), false, 1e-3);
        let theta = 0.5;
        let out = s.step(&SupervisorInput { pitch_rad: 0.01, pitch_rate_rad_s: 0.0, ax_mps2: 5.0, link_angle_rad: [theta; 4] });
        for c in Corner::ALL {
            let i = c as usize;
            if c.is_front() {
                assert!(out.reference_rad[i] < theta, "{c}: {}", out.reference_rad[i]);
            } else {
                assert!(out.reference_rad[i] > theta, "{c}: {}", out.reference_rad[i]);
            }
        }
        // Kp * e exactly, front and rear.
        assert!((out.delta_rad[0] - 70.0 * -0.01).abs() < 1e-12);
        assert!((out.delta_rad[2] - 400.0 * 0.01).abs() < 1e-12);
    }

    #[test]
    fn at_rest_with_offset_the_reference_is_the_offset() {
        let mut s = Supervisor::new(&config(), true, 1e-3);
        let out = s.step(&SupervisorInput { link_angle_rad: [0.0; 4], ..Default::default() });
        for i in 0..4 {
            // atan(3 * (0 - 1.5)) = -1.352 rad, so f = theta_off * (1/2 + 1.352/pi).
            let expected = 90f64.to_radians() * (0.5 + (4.5f64).atan() / std::f64::consts::PI);
            assert!((out.reference_rad[i] - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn sat_a_keeps_the_reference_in_range() {
        let mut s = Supervisor::new(&config(), false, 1e-3);
        let big = s.step(&SupervisorInput { pitch_rad: -1.0, ax_mps2: 9.0, link_angle_rad: [3.0; 4], ..Default::default() });
        let small = s.step(&SupervisorInput { pitch_rad: 1.0, ax_mps2: 9.0, link_angle_rad: [0.0; 4], ..Default::default() });
        for i in 0..4 {
            assert!((0.0..=170f64.to_radians()).contains(&big.reference_rad[i]));
            assert!((0.0..=170f64.to_radians()).contains(&small.reference_rad[i]));
        }
        assert_eq!(big.reference_rad[0], 170f64.to_radians());
        assert_eq!(small.reference_rad[0], 0.0);
    }

    #[test]
    fn braking_blends_like_accelerating_with_abs_ax() {
        let cfg = config();
        let mut a = Supervisor::new(&cfg, true, 1e-3);
        let mut b = Supervisor::new(&cfg, true, 1e-3);
        let input = SupervisorInput { link_angle_rad: [0.3; 4], ..Default::default() };
        let acc = a.step(&SupervisorInput { ax_mps2: 8.0, ..input });
        let brk = b.step(&SupervisorInput { ax_mps2: -8.0, ..input });
        assert_eq!(acc.blend_rad, brk.blend_rad);
    }

    #[test]
    fn ax_filter_is_a_first_order_lag_from_the_first_reading() {
        let mut cfg = config();
        cfg.ax_filter_s = 0.1;
        let mut s = Supervisor::new(&cfg, false, 1e-3);
        let input = SupervisorInput { link_angle_rad: [0.3; 4], ..Default::default() };
        // The first reading sets the state: no lag from zero at start.
        let first = s.step(&SupervisorInput { ax_mps2: 2.0, ..input });
        assert_eq!(first.blend_rad[0], blend(0.3, 0.0, 2.0, 3.0, 1.5));
        // A step from 2 to 10 m/s^2: after one time constant (100 periods)
        // the filtered a_x is 10 - 8/e.
        let mut out = first;
        for _ in 0..100 {
            out = s.step(&SupervisorInput { ax_mps2: 10.0, ..input });
        }
        let ax = 10.0 - 8.0 * (-1.0f64).exp();
        assert!((out.blend_rad[0] - blend(0.3, 0.0, ax, 3.0, 1.5)).abs() < 1e-12);
        // Without the filter the step reaches the blend at once.
        let mut direct = Supervisor::new(&config(), false, 1e-3);
        direct.step(&SupervisorInput { ax_mps2: 2.0, ..input });
        let now = direct.step(&SupervisorInput { ax_mps2: 10.0, ..input });
        assert_eq!(now.blend_rad[0], blend(0.3, 0.0, 10.0, 3.0, 1.5));
    }
}
