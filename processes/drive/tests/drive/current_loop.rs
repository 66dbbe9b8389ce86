//! Discrete stability of the current loops C1/C2 at the chosen substep
//! rate, by the closed-loop poles and by simulated steps on a locked link.

use crate::common::preset;
use savgs_config::maneuver::ActuatorEnvelope;
use savgs_config::Corner;
use savgs_config::Preset;
use savgs_drive::{Drive, DriveInput};

fn locked() -> DriveInput {
    DriveInput {
        link_angle_rad: 0.0,
        link_speed_rad_s: 0.0,
        link_accel_rad_s2: 0.0,
        reference_rad: Some(0.0),
        ax_mps2: 0.0,
        envelope: ActuatorEnvelope::Continuous,
    }
}

/// The closed-loop eigenvalues of one current axis at standstill, as the
/// drive implements it: plant by the implicit midpoint rule over h, PI with
/// forward integration, v = V_max (Kp e + I):
///   i' = a i + b V (Kp (r - i) + I),  I' = I + Ki h (r - i).
/// Returns (lambda1, lambda2) as (re, im) pairs.
fn poles(p: &Preset, kp: f64, ki: f64, rate_hz: f64) -> [(f64, f64); 2] {
    let a_ = &p.actuator;
    let h = 1.0 / rate_hz;
    let gl = (1.0 + a_.stator_resistance_ohm / a_.iron_loss_resistance_ohm) * a_.stator_inductance_h;
    let r = a_.stator_resistance_ohm;
    let a = (1.0 - 0.5 * h * r / gl) / (1.0 + 0.5 * h * r / gl);
    let b = (h / gl) / (1.0 + 0.5 * h * r / gl);
    let v = a_.bridge_efficiency * a_.dc_bus_voltage_v / 3f64.sqrt();
    // [[a - b V Kp, b V], [-Ki h, 1]]
    let (m11, m12, m21, m22) = (a - b * v * kp, b * v, -ki * h, 1.0);
    let tr = m11 + m22;
    let det = m11 * m22 - m12 * m21;
    let disc = tr * tr / 4.0 - det;
    if disc >= 0.0 {
        [(tr / 2.0 + disc.sqrt(), 0.0), (tr / 2.0 - disc.sqrt(), 0.0)]
    } else {
        [(tr / 2.0, (-disc).sqrt()), (tr / 2.0, -(-disc).sqrt())]
    }
}

#[test]
fn c1_c2_poles_are_real_positive_and_inside_the_unit_circle_at_the_chosen_rate_not_at_half() {
    let p = preset();
    let rate = p.actuator.current_loop_rate_hz;
    for (kp, ki) in [(p.actuator.current_loop_d.kp, p.actuator.current_loop_d.ki), (p.actuator.current_loop_q.kp, p.actuator.current_loop_q.ki)] {
        for (re, im) in poles(&p, kp, ki, rate) {
            assert!(im == 0.0 && re > 0.0 && re < 1.0, "rate {rate} Hz, Kp {kp}: pole {re} + {im} i");
        }
    }
    // Half the rate: C1 has a negative real pole (a sign-alternating,
    // overshooting response).
    let half = poles(&p, p.actuator.current_loop_d.kp, p.actuator.current_loop_d.ki, rate / 2.0);
    assert!(half.iter().any(|&(re, im)| im == 0.0 && re < -0.1), "{half:?}");
    // A quarter of the rate: outside the unit circle.
    let quarter = poles(&p, p.actuator.current_loop_d.kp, p.actuator.current_loop_d.ki, rate / 4.0);
    assert!(quarter.iter().any(|&(re, im)| re.hypot(im) > 1.0), "{quarter:?}");
}

struct StepResponse {
    overshoot: f64,
    /// Sign changes of the error after the response first reaches the target.
    crossings: usize,
    final_error: f64,
}

/// Current step on a locked link in current mode, on axis d or q.
fn step_response(p: &Preset, d_axis: bool, amp: f64, periods: usize) -> StepResponse {
    let mut drive = Drive::new(p, Corner::FrontLeft, 0.0).unwrap();
    let mut trace = Vec::new();
    for _ in 0..periods {
        let (d, q) = if d_axis { (amp, 0.0) } else { (0.0, amp) };
        drive.step_current(&locked(), d, q);
        for s in drive.substeps() {
            trace.push(if d_axis { s.i_dm_a } else { s.i_qm_a });
            assert!(s.modulation_squared <= 1.0 + 1e-12);
        }
    }
    let peak = trace.iter().cloned().fold(f64::MIN, f64::max);
    let mut crossings: usize = 0;
    let mut last = -1.0;
    for &i in &trace {
        let e = (i - amp).signum();
        if e != 0.0 && e != last {
            crossings += 1;
            last = e;
        }
    }
    StepResponse { overshoot: (peak - amp) / amp, crossings: crossings.saturating_sub(1), final_error: (trace[trace.len() - 1] - amp) / amp }
}

#[test]
fn locked_link_current_steps_settle_without_overshoot_at_the_chosen_rate_and_ring_at_half() {
    let p = preset();
    // d axis (C1, the fast loop): 1 A keeps the modulation linear (m ~ 0.6).
    let d = step_response(&p, true, 1.0, 3);
    println!(
        "d axis at {} kHz: overshoot {:.4}, crossings {}, final error {:.2e}",
        p.actuator.current_loop_rate_hz * 1e-3,
        d.overshoot,
        d.crossings,
        d.final_error
    );
    assert!(d.overshoot <= 0.10 && d.crossings <= 1 && d.final_error.abs() < 0.01);
    // q axis (C2): 4 A, ten times slower loop.
    let q = step_response(&p, false, 4.0, 10);
    println!("q axis: overshoot {:.4}, crossings {}, final error {:.2e}", q.overshoot, q.crossings, q.final_error);
    assert!(q.overshoot <= 0.10 && q.crossings <= 1 && q.final_error.abs() < 0.01);

    let mut half = p.clone();
    half.actuator.current_loop_rate_hz /= 2.0;
    let dh = step_response(&half, true, 1.0, 3);
    println!("d axis at half rate: overshoot {:.4}, crossings {}", dh.overshoot, dh.crossings);
    assert!(dh.overshoot > 0.10 && dh.overshoot > 2.0 * d.overshoot.max(0.0) && dh.crossings > d.crossings, "half rate not worse");
}

#[test]
fn rates_that_do_not_divide_the_period_are_refused() {
    let mut p = preset();
    p.actuator.current_loop_rate_hz = 40_500.0;
    assert!(Drive::new(&p, Corner::RearLeft, 0.0).is_err());
    assert!(Drive::new(&preset(), Corner::RearLeft, f64::NAN).is_err());
}
