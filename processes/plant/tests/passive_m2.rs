//! Passive manoeuvre 2 in-process: the car tracks its profile.

mod common;

use common::*;

#[test]
fn m2_tracks_its_speed_profile() {
    let p = preset();
    let m = maneuver("m2");
    let s = run(&p, &m, m.duration(), locked);
    let worst = s.iter().map(|o| (o.chassis.speed_mps - o.chassis.speed_ref_mps).abs()).fold(0.0, f64::max);
    let peak = s.iter().map(|o| o.chassis.speed_mps).fold(0.0, f64::max);
    let max_pitch = s.iter().map(|o| o.chassis.pitch_rad.abs()).fold(0.0, f64::max);
    let max = max_abs_error(&s);
    println!(
        "m2: worst speed error {worst:.3} m/s, peak {:.2} km/h, peak |pitch| {:.3} deg, max |E_err| {max:.3e} J",
        peak * 3.6,
        max_pitch.to_degrees()
    );
    let rms = (s.iter().map(|o| (o.chassis.speed_mps - o.chassis.speed_ref_mps).powi(2)).sum::<f64>() / s.len() as f64).sqrt();
    println!("m2: rms speed error {rms:.3} m/s");
    // The worst error sits at the kinks of the profile (6.5 m/s^2 ramps start
    // and stop instantly); the rms shows the tracking.
    assert!(worst < 1.0, "speed error {worst} m/s");
    assert!(rms < 0.25, "rms speed error {rms} m/s");
    assert!((peak - 120.0 / 3.6).abs() < 0.5);
    assert!((s.last().unwrap().chassis.speed_mps - 50.0 / 3.6).abs() < 0.2);
    assert!(max < 3.0);
}
