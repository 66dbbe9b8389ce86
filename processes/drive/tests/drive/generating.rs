//! The generating speed limit of eq. (23): a back-driven link.

use crate::common::{preset, Bench};
use savgs_config::actuator::GeneratingLimitMode;
use savgs_config::maneuver::ActuatorEnvelope;
use savgs_config::{Corner, Preset};
use savgs_drive::{limit, Drive};

/// Torque mode with `i_qm` against (or with) an external torque pushing the
/// link; returns (max link speed, mean DC power over the last 100 periods).
fn back_driven(i_qm: f64, ext_nm: f64) -> (f64, f64, bool) {
    back_driven_with(&preset(), i_qm, ext_nm)
}

fn back_driven_with(p: &Preset, i_qm: f64, ext_nm: f64) -> (f64, f64, bool) {
    let dt = 1.0 / p.sim.actuator_rate_hz;
    let mut drive = Drive::new(p, Corner::RearLeft, 0.0).unwrap();
    let mut bench = Bench::new(p, 0.0);
    bench.ext = ext_nm;
    let (mut w_max, mut p_tail, mut speed_flag) = (0.0f64, 0.0, false);
    let n = 600;
    for k in 0..n {
        let input = bench.input(None, 0.0, ActuatorEnvelope::Continuous);
        let out = drive.step_current(&input, 0.0, i_qm);
        speed_flag |= out.limits.has(limit::SPEED);
        bench.advance(&out, dt);
        w_max = w_max.max(bench.omega);
        if k >= n - 100 {
            p_tail += out.period.dc_power_w / 100.0;
        }
    }
    (w_max, p_tail, speed_flag)
}

#[test]
fn back_driven_link_in_generator_mode_is_held_near_the_generating_speed_limit() {
    let p = preset();
    let w_g_link = p.actuator.generating_speed_limit_rad_s / p.actuator.gear_ratio;
    // -3 A brakes with ~47 N m at the link; 60 N m pushes the link on.
    let (w, p_dc, flag) = back_driven(-3.0, 60.0);
    println!("generating: max link speed {w:.4} rad/s (w_g_max {w_g_link:.4}), DC power {p_dc:.1} W");
    assert!(flag);
    assert!(p_dc < 0.0, "not regenerating: {p_dc} W");
    // Proportional feedback (23b): held within 2 % of the limit.
    assert!(w <= 1.02 * w_g_link, "{w} rad/s");
    assert!(w >= 0.98 * w_g_link, "limit never approached: {w}");
    // Motoring with the load that pushes the link on: the drive will have
    // to brake it, so the generating limit holds here too (preset mode
    // "overhauling-load"), and the drive brakes at the limit.
    assert_eq!(p.actuator.generating_limit_mode, GeneratingLimitMode::OverhaulingLoad);
    let (w_assist, p_assist, _) = back_driven(3.0, 60.0);
    println!("motoring an overhauling load: max link speed {w_assist:.4} rad/s, DC power {p_assist:.1} W");
    // The proportional feedback (23b) now also has to overcome the +3 A the
    // test commands: a larger droop (measured 9 %).
    assert!(w_assist <= 1.12 * w_g_link, "{w_assist} rad/s");
    assert!(p_assist < 0.0, "not regenerating at the limit: {p_assist} W");
    // The literal reading (the commanded torque's mode) lets the same drive
    // motor the link on past w_g_max.
    let mut literal = p.clone();
    literal.actuator.generating_limit_mode = GeneratingLimitMode::CommandedTorque;
    let (w_lit, _, _) = back_driven_with(&literal, 3.0, 60.0);
    println!("commanded-torque mode: max link speed {w_lit:.3} rad/s");
    assert!(w_lit > 1.3 * w_g_link, "{w_lit}");
}

#[test]
fn motoring_against_the_load_runs_up_to_the_motoring_speed_limit() {
    let p = preset();
    let w_g_link = p.actuator.generating_speed_limit_rad_s / p.actuator.gear_ratio;
    let w_m_link = p.actuator.motoring_speed_limit_rad_s / p.actuator.gear_ratio;
    // 6 A (about 74 N m at the link) against a 20 N m load.
    let (w, p_dc, flag) = back_driven(6.0, -20.0);
    println!("motoring against the load: max link speed {w:.4} rad/s (w_m_max {w_m_link:.4}), DC power {p_dc:.1} W");
    assert!(flag);
    assert!(p_dc > 0.0, "{p_dc} W");
    assert!(w > 1.3 * w_g_link, "held at the generating limit: {w}");
    // The droop of the proportional feedback (23b) under the 6 A command
    // (measured 3 %).
    assert!(w <= 1.05 * w_m_link, "{w} rad/s");
    assert!(w >= 0.98 * w_m_link, "motoring limit never approached: {w}");
}
