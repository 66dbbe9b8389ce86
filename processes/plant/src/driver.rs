//! The driver: tracks the manoeuvre's reference speed with throttle and
//! brake: feedforward of the reference acceleration (and of the estimated
//! resistance) plus PI on the speed error, sampled once per actuator period
//! like an ECU, with conditional integration as anti-windup. In braking
//! the feedforward previews the reference by the brake anticipation time,
//! as a driver who knows the brake pressure lag of the car.

use savgs_config::maneuver::SpeedRef;
use savgs_config::vehicle::Driver as DriverParams;

/// What the driver needs to know of the car to turn a force into pedals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriverModel {
    /// Mass plus rotating inertias reflected to the road [kg].
    pub effective_mass_kg: f64,
    /// Resistance estimate F = r0 + r2 v^2 [N].
    pub r0_n: f64,
    pub r2_n_s2_per_m2: f64,
    /// Drive force available at speed v: min(f_low, p / v) [N, W].
    pub drive_force_low_n: f64,
    pub drive_power_w: f64,
    /// Brake force at full pedal [N].
    pub brake_force_n: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Driver {
    pub params: DriverParams,
    pub model: DriverModel,
    /// Integral of the speed error [m].
    pub integral_m: f64,
    /// The pedals of the previous period.
    pub last: Pedals,
}

/// Pedal commands, 0..1 each.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pedals {
    pub throttle: f64,
    pub brake: f64,
}

impl Driver {
    pub fn new(params: DriverParams, model: DriverModel) -> Driver {
        Driver { params, model, integral_m: 0.0, last: Pedals::default() }
    }

    /// The force the driver asks for at speed `v` without the integral.
    fn force_without_integral(&self, r: &SpeedRef, v: f64) -> f64 {
        let m = &self.model;
        m.effective_mass_kg * (r.accel_mps2 + self.params.kp_per_s * (r.speed_mps - v)) + m.r0_n * v.signum().max(0.0) + m.r2_n_s2_per_m2 * v * v
    }

    /// Sets the integral so that the commanded force is `force` (bumpless
    /// start at an equilibrium).
    pub fn preset_force(&mut self, r: &SpeedRef, v: f64, force: f64) {
        if self.params.ki_per_s2 > 0.0 {
            self.integral_m = (force - self.force_without_integral(r, v)) / (self.model.effective_mass_kg * self.params.ki_per_s2);
        }
    }

    /// The reference acceleration to feed forward: `ahead` is the reference
    /// `brake_anticipation_s` later. While either brakes (a < 0) the
    /// driver anticipates the brake lag and uses `ahead` (onset and release
    /// alike), except into a stop: a driver does not release the brake
    /// before the car stands. Otherwise (throttle, no lag) the present value.
    pub fn feedforward_accel(now: &SpeedRef, ahead: &SpeedRef) -> f64 {
        let ahead_at_rest = ahead.speed_mps == 0.0 && ahead.accel_mps2 == 0.0;
        if (now.accel_mps2 < 0.0 || ahead.accel_mps2 < 0.0) && !ahead_at_rest {
            ahead.accel_mps2
        } else {
            now.accel_mps2
        }
    }

    /// One period of `dt` seconds: pedals for reference `r` (and `ahead`,
    /// the reference `brake_anticipation_s` later) at speed `v`.
    pub fn update(&mut self, r: &SpeedRef, ahead: &SpeedRef, v: f64, dt: f64) -> Pedals {
        let m = self.model;
        let r = &SpeedRef { speed_mps: r.speed_mps, accel_mps2: Self::feedforward_accel(r, ahead) };
        if r.speed_mps == 0.0 && r.accel_mps2 == 0.0 && v.abs() < 0.3 {
            // At rest, or finishing a stop the reference has already ended:
            // keep the pedal where it was until the car stands, then hold it.
            self.integral_m = 0.0;
            let brake = if v.abs() > 0.01 { self.last.brake.max(self.params.hold_brake) } else { self.params.hold_brake };
            self.last = Pedals { throttle: 0.0, brake };
            return self.last;
        }
        let e = r.speed_mps - v;
        let f = self.force_without_integral(r, v) + m.effective_mass_kg * self.params.ki_per_s2 * self.integral_m;
        let f_drive = m.drive_force_low_n.min(m.drive_power_w / v.abs().max(1e-3));
        let pedals = if f >= 0.0 {
            Pedals { throttle: (f / f_drive).min(1.0), brake: 0.0 }
        } else {
            Pedals { throttle: 0.0, brake: (-f / m.brake_force_n).min(1.0) }
        };
        let saturated = pedals.throttle >= 1.0 || pedals.brake >= 1.0;
        if !saturated || (f > 0.0) != (e > 0.0) {
            self.integral_m += e * dt;
        }
        self.last = pedals;
        pedals
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(v: f64, a: f64) -> SpeedRef {
        SpeedRef { speed_mps: v, accel_mps2: a }
    }

    #[test]
    fn the_driver_anticipates_braking_but_not_throttle_nor_the_stop() {
        // Brake onset ahead: anticipated.
        assert_eq!(Driver::feedforward_accel(&r(27.8, 0.0), &r(27.0, -10.8)), -10.8);
        // Brake release into a cruise ahead: anticipated.
        assert_eq!(Driver::feedforward_accel(&r(14.0, -2.0), &r(13.9, 0.0)), 0.0);
        // Into a stop: the brake is held until the car stands.
        assert_eq!(Driver::feedforward_accel(&r(0.5, -10.8), &r(0.0, 0.0)), -10.8);
        // Throttle onset: no lag, no anticipation.
        assert_eq!(Driver::feedforward_accel(&r(0.0, 0.0), &r(0.4, 4.3)), 0.0);
        assert_eq!(Driver::feedforward_accel(&r(10.0, 4.3), &r(10.4, 4.3)), 4.3);
    }
}
