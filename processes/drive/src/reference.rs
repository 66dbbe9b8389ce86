//! Reference handling of the drive (docs/architecture.md, "Supervision"): Sat A,
//! bumpless start and restart, the hold of a late reference, and the ramp to
//! link rotation 0 when the supervisor is lost.

/// The tracked reference. It ramps at `rate` from where it is to the
/// target until it reaches it, then follows the supervisor's reference
/// directly. A missing reference (None, or a non-finite value) is first
/// late: the last one is held for up to `hold` periods in a row, as an ECU
/// holds the last value of a late bus frame until its timeout, and the
/// reference that comes back within them is followed at once. Past them the
/// supervisor is lost: the target is 0 and the reference ramps; its return
/// ramps again from the tracked value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceShaper {
    tracked: f64,
    ramping: bool,
    rate: f64,
    theta_max: f64,
    /// Periods a missing reference is held before the ramp to 0.
    hold: u32,
    /// Missing references in a row.
    missing: u32,
}

impl ReferenceShaper {
    /// Starts from the measured angle (clamped by Sat A), ramping; holds a
    /// missing reference for `hold_periods` periods.
    pub fn new(initial_rad: f64, rate_rad_per_s: f64, theta_max_rad: f64, hold_periods: u32) -> ReferenceShaper {
        ReferenceShaper {
            tracked: sat_a(initial_rad, theta_max_rad),
            ramping: true,
            rate: rate_rad_per_s,
            theta_max: theta_max_rad,
            hold: hold_periods,
            missing: 0,
        }
    }

    pub fn tracked(&self) -> f64 {
        self.tracked
    }

    pub fn is_ramping(&self) -> bool {
        self.ramping
    }

    /// The reference for one period of length `dt`.
    pub fn update(&mut self, supervisor: Option<f64>, dt: f64) -> f64 {
        let target = match supervisor {
            Some(r) if r.is_finite() => Some(sat_a(r, self.theta_max)),
            _ => None,
        };
        match target {
            None if self.missing < self.hold => self.missing += 1,
            None => {
                self.ramping = true;
                self.tracked = toward(self.tracked, 0.0, self.rate * dt);
            }
            Some(t) if self.ramping => {
                self.missing = 0;
                self.tracked = toward(self.tracked, t, self.rate * dt);
                self.ramping = self.tracked != t;
            }
            Some(t) => {
                self.missing = 0;
                self.tracked = t;
            }
        }
        self.tracked
    }
}

/// Sat A: the reference stays in [0, theta_max] (paper eq. 21, Fig. 10).
pub fn sat_a(theta: f64, theta_max: f64) -> f64 {
    theta.clamp(0.0, theta_max)
}

fn toward(from: f64, to: f64, max_step: f64) -> f64 {
    if (to - from).abs() <= max_step {
        to
    } else {
        from + max_step.copysign(to - from)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    const PI: f64 = std::f64::consts::PI;

    #[test]
    fn bumpless_start_lock_loss_and_return() {
        let dt = 1e-3;
        let mut r = ReferenceShaper::new(1.0, PI, 170f64.to_radians(), 0);
        // Ramps from the measured 1.0 rad towards 1.5 at pi rad/s.
        assert!((r.update(Some(1.5), dt) - (1.0 + PI * dt)).abs() < 1e-12);
        for _ in 0..200 {
            r.update(Some(1.5), dt);
        }
        assert_eq!(r.tracked(), 1.5);
        assert!(!r.is_ramping());
        // Locked: follows steps directly; Sat A clamps.
        assert_eq!(r.update(Some(1.2), dt), 1.2);
        assert_eq!(r.update(Some(-0.3), dt), 0.0);
        assert_eq!(r.update(Some(9.0), dt), 170f64.to_radians());
        // Supervisor lost: ramps to 0.
        let before = r.tracked();
        assert!((r.update(None, dt) - (before - PI * dt)).abs() < 1e-12);
        assert!(r.is_ramping());
        assert!((r.update(Some(f64::NAN), dt) - (before - 2.0 * PI * dt)).abs() < 1e-12);
        for _ in 0..2000 {
            r.update(None, dt);
        }
        assert_eq!(r.tracked(), 0.0);
        // Back: ramps up, no jump.
        assert!((r.update(Some(1.0), dt) - PI * dt).abs() < 1e-12);
    }

    #[test]
    fn a_late_reference_is_held_and_a_lost_one_ramps_to_zero() {
        let dt = 1e-3;
        let mut r = ReferenceShaper::new(2.0, PI, 170f64.to_radians(), 3);
        for _ in 0..2000 {
            r.update(Some(2.0), dt);
        }
        assert!(!r.is_ramping());
        // Late for up to 3 periods: held, and what comes back is followed at once.
        for _ in 0..3 {
            assert_eq!(r.update(None, dt), 2.0);
        }
        assert!(!r.is_ramping());
        assert_eq!(r.update(Some(1.0), dt), 1.0);
        // The count starts again after each reference.
        for _ in 0..3 {
            assert_eq!(r.update(None, dt), 1.0);
        }
        assert_eq!(r.update(Some(0.5), dt), 0.5);
        // A fourth in a row: lost, the ramp to 0 begins.
        for _ in 0..3 {
            r.update(None, dt);
        }
        assert!((r.update(None, dt) - (0.5 - PI * dt)).abs() < 1e-12);
        assert!(r.is_ramping());
        // Back: ramps from where it is, no jump.
        assert!((r.update(Some(1.0), dt) - (0.5 - PI * dt + PI * dt)).abs() < 1e-12);
        assert!(r.is_ramping());
    }
}
