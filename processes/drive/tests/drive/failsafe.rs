//! Reference handling: Sat A, the ramp to 0 when the supervisor is lost,
//! and the bumpless restart from the measured angle.

use crate::common::{preset, Bench};
use savgs_config::maneuver::ActuatorEnvelope;
use savgs_config::Corner;
use savgs_drive::Drive;

#[test]
fn supervisor_loss_ramps_to_zero_and_a_restarted_drive_starts_bumpless() {
    let p = preset();
    let dt = 1.0 / p.sim.actuator_rate_hz;
    let rate = p.sim.reference_ramp_rad_per_s;
    let mut drive = Drive::new(&p, Corner::FrontLeft, 0.0).unwrap();
    let mut bench = Bench::new(&p, 20.0);
    // Sat A: a reference above theta_max is clamped.
    for _ in 0..1500 {
        let out = drive.step(&bench.input(Some(9.0), 0.0, ActuatorEnvelope::Continuous));
        assert!(out.period.reference_used_rad <= p.control.theta_max_rad);
        bench.advance(&out, dt);
    }
    assert!((bench.theta - p.control.theta_max_rad).abs() < 5e-3, "{}", bench.theta);
    // Supervisor gone: the last reference is held for reference_hold_ms,
    // then the tracked reference ramps down at the ramp rate.
    let hold = (p.sim.reference_hold_s / dt).round() as usize;
    assert!(hold > 0, "the preset holds a late reference");
    let mut prev = p.control.theta_max_rad;
    for i in 0..1500 + hold {
        let out = drive.step(&bench.input(None, 0.0, ActuatorEnvelope::Continuous));
        if i < hold {
            assert_eq!(out.period.reference_used_rad, p.control.theta_max_rad, "held in period {i}");
        } else {
            assert!(prev - out.period.reference_used_rad <= rate * dt * (1.0 + 1e-9));
        }
        prev = out.period.reference_used_rad;
        bench.advance(&out, dt);
    }
    assert_eq!(prev, 0.0);
    assert!(bench.theta.abs() < 5e-3);

    // A drive restarted with the link at 1.2 rad: the reference starts there.
    bench.theta = 1.2;
    bench.omega = 0.0;
    bench.torque = 0.0;
    let mut fresh = Drive::new(&p, Corner::FrontLeft, bench.theta).unwrap();
    let out = fresh.step(&bench.input(Some(0.4), 0.0, ActuatorEnvelope::Continuous));
    assert!((out.period.reference_used_rad - (1.2 - rate * dt)).abs() < 1e-12);
    // No torque kick: B sees the small ramp error only.
    assert!(out.period.link_torque_nm.abs() < 0.2 * p.actuator.link_torque_continuous_nm, "{}", out.period.link_torque_nm);
}
