//! The drive's controllers with anti-windup by conditional integration
//! (paper section IV, ref. [32]): the integrator is held while the output is
//! saturated and the error would drive it further into saturation.

/// Position loop B: PID on the link-angle error [rad] -> i_qm* [A] (Table III).
/// The derivative acts on the measured link speed, not on the error, so a
/// step of the reference does not kick the current reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionPid {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// Integral term Ki * integral(th_err) [A].
    pub integral: f64,
}

/// What B produced in one period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidOutput {
    /// The unsaturated output i_qm1* [A].
    pub raw: f64,
    /// Whether the integrator was held (anti-windup).
    pub held: bool,
}

impl PositionPid {
    pub fn new(kp: f64, ki: f64, kd: f64) -> PositionPid {
        PositionPid { kp, ki, kd, integral: 0.0 }
    }

    /// u = Kp e + Ki int(e) - Kd w_link; then the integrator advances by
    /// Ki e dt unless u lies outside [lo, hi] on the side e pushes towards.
    pub fn step(&mut self, err: f64, link_speed: f64, lo: f64, hi: f64, dt: f64) -> PidOutput {
        let raw = self.kp * err + self.integral - self.kd * link_speed;
        let held = (raw >= hi && err > 0.0) || (raw <= lo && err < 0.0);
        if !held {
            self.integral += self.ki * err * dt;
        }
        PidOutput { raw, held }
    }
}

/// A current loop (C1 or C2): PI on a current error [A] -> modulation index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentPi {
    pub kp: f64,
    pub ki: f64,
    /// Integral term Ki * integral(err) [-].
    pub integral: f64,
}

impl CurrentPi {
    pub fn new(kp: f64, ki: f64) -> CurrentPi {
        CurrentPi { kp, ki, integral: 0.0 }
    }

    /// The unsaturated output Kp e + Ki int(e).
    pub fn output(&self, err: f64) -> f64 {
        self.kp * err + self.integral
    }

    /// Advances the integrator by Ki e h, unless the output was limited
    /// (`saturated`) and the error has the sign of the unlimited output.
    pub fn integrate(&mut self, err: f64, raw: f64, saturated: bool, h: f64) -> bool {
        let held = saturated && err * raw > 0.0;
        if !held {
            self.integral += self.ki * err * h;
        }
        held
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conditional_integration_holds_only_into_saturation() {
        let mut b = PositionPid::new(200.0, 1064.4, 8.35);
        let o = b.step(1.0, 0.0, -8.0, 8.0, 1e-3);
        assert!(o.held && b.integral == 0.0 && o.raw == 200.0);
        let o = b.step(-1.0, 0.0, -8.0, 8.0, 1e-3);
        assert!(o.held);
        let o = b.step(0.01, 0.0, -8.0, 8.0, 1e-3);
        assert!(!o.held && (b.integral - 1064.4e-5).abs() < 1e-12);
        // Saturated high, error reversing: integrates (leaves saturation).
        let mut c = CurrentPi::new(0.5995, 276.983);
        assert!(!c.integrate(-1.0, 2.0, true, 25e-6));
        assert!(c.integral < 0.0);
        assert!(c.integrate(1.0, 2.0, true, 25e-6));
    }
}
