//! The power limit of eq. (25) and the modulation circle of eq. (24).

use crate::common::{preset, Bench};
use savgs_config::maneuver::ActuatorEnvelope;
use savgs_config::Corner;
use savgs_drive::{limit, Drive};

#[test]
fn dc_power_stays_within_the_soft_limit_and_m_within_the_circle_at_every_substep() {
    let p = preset();
    let p_max = p.actuator.power_limit_w;
    let dt = 1.0 / p.sim.actuator_rate_hz;
    let mut drive = Drive::new(&p, Corner::FrontRight, 0.0).unwrap();
    // A weak spring and peak limits: steps that ask for 205 N m at several
    // rad/s, i.e. well over 500 W.
    let mut bench = Bench::new(&p, 5.0);
    let (mut p_hi, mut p_lo, mut limited, mut m_max, mut demand) = (f64::MIN, f64::MAX, 0, 0.0f64, 0.0f64);
    // Upward steps motor against the spring; downward ones are driven by it
    // and held to the generating speed limit (eq. 23a), at lower power.
    for (target, periods) in [(2.5, 1500), (0.2, 1500), (2.8, 1500), (0.3, 1500), (2.6, 1500)] {
        for _ in 0..periods {
            let out = drive.step(&bench.input(Some(target), -11.0, ActuatorEnvelope::AccelerationBlend));
            for s in drive.substeps() {
                assert!(s.modulation_squared <= 1.0 + 1e-12, "m^2 = {}", s.modulation_squared);
                m_max = m_max.max(s.modulation_squared.sqrt());
            }
            assert!(out.period.modulation_max <= 1.0 + 1e-12);
            p_hi = p_hi.max(out.period.dc_power_w);
            p_lo = p_lo.min(out.period.dc_power_w);
            if out.limits.has(limit::POWER) {
                limited += 1;
                // What the torque reference would need at this speed.
                demand = demand.max(out.period.link_torque_limit_nm * bench.omega.abs());
            }
            bench.advance(&out, dt);
        }
    }
    println!("DC power {p_lo:.1} .. {p_hi:.1} W, {limited} periods power-limited, max m {m_max:.4}, peak torque x speed {demand:.0} W");
    assert!(limited > 50, "the power limit was never reached");
    assert!(demand > 1.5 * p_max, "the test did not demand more than the limit");
    assert!(p_hi <= 1.1 * p_max, "DC power {p_hi} W above {} W", 1.1 * p_max);
    assert!(p_hi >= 0.9 * p_max, "limit not reached: {p_hi} W");
    // Regeneration is bounded by the torque limit, not by (25) (see
    // bridge.rs): 205 N m at several rad/s returns more than 500 W.
    assert!(p_lo > -2.0 * p_max, "regeneration {p_lo} W");
    assert!(m_max > 0.99, "the voltage circle was never reached");
}
