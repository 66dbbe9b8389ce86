//! Energy books: convergence with the step size, driven links with the port
//! work counted, unpowered links reverting to rotation 0.

mod common;

use common::*;
use savgs_plant::LinkDrive;
use std::f64::consts::PI;

/// RK4: halving the step divides the truncation error by ~16. Coarse steps
/// (1, 2, 4 substeps per 1 ms period) keep the error far above rounding.
/// Manoeuvre 2 at speed: no stiff term acts (no wheel near its brake band,
/// no tire below its low speed), so the step is plain RK4.
#[test]
fn energy_error_shrinks_with_the_integrator_order() {
    let m = maneuver("m2");
    let mut errors = Vec::new();
    for substeps in [1u32, 2, 4] {
        let mut p = preset();
        p.sim.plant_substeps = substeps;
        p.sim.plant_substeps_low_speed = substeps;
        let s = run(&p, &m, 4.0, locked);
        errors.push(max_abs_error(&s));
    }
    println!("max |E_err| at 1, 2, 4 substeps: {errors:?}; ratios {:.1} {:.1}", errors[0] / errors[1], errors[1] / errors[2]);
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(ratio > 8.0 && ratio < 40.0, "ratio {ratio} not fourth order: {errors:?}");
    }
}

/// The brakes are implicit at the coarse step: a fade band of 0.01 rad/s
/// (|lambda| h = 280 at full pedal and 1 ms, 100 times past explicit RK4's
/// limit) brakes manoeuvre 1's car to rest and holds it there, with the
/// books closed and the wheels stopped.
#[test]
fn a_narrow_brake_band_stops_and_holds_the_car_at_the_coarse_step() {
    let mut p = preset();
    p.vehicle.brakes.smoothing_rad_s = 0.01;
    p.sim.plant_substeps = 1;
    p.sim.plant_substeps_low_speed = 1;
    let m = maneuver("m1");
    let s = run(&p, &m, 14.0, locked);
    let last = s.last().unwrap();
    let max = max_abs_error(&s);
    let spin = last.corners.iter().map(|c| c.wheel_speed_rad_s.abs()).fold(0.0, f64::max);
    println!("band 0.01 rad/s at 1 ms: max |E_err| {max:.3e} J, speed at 14 s {:.2e} m/s, wheel spin {spin:.2e} rad/s", last.chassis.speed_mps);
    assert!(last.chassis.speed_mps.abs() < 1e-3 && spin < 1e-2, "at rest: {} m/s, {spin} rad/s", last.chassis.speed_mps);
    assert!(max < 0.1, "max |E_err| = {max} J");
}

#[test]
fn driven_links_energy_books_close_with_the_port_work() {
    let p = preset();
    let m = maneuver("m2");
    // Sinusoidal torques that rotate the links well away from 0 while the
    // car accelerates: the strut force fights back.
    let drive = |t: f64| {
        let w = 2.0 * PI * 0.5 * t;
        [
            LinkDrive::Torque(15.0 * (1.0 - w.cos())),
            LinkDrive::Torque(15.0 * (1.0 - w.cos())),
            LinkDrive::Torque(-12.0 * (1.0 - w.cos())),
            LinkDrive::Torque(30.0),
        ]
    };
    let s = run(&p, &m, 5.0, drive);
    let last = s.last().unwrap();
    let max_theta = s.iter().map(|o| o.corners[0].link_angle_rad.abs()).fold(0.0, f64::max);
    assert!(max_theta > 0.2 && max_theta < 3.0, "the links move within 0..180 deg: {max_theta}");
    let port: f64 = last.corners.iter().map(|c| c.link_port_work_j).sum();
    assert!((port - last.energy.link_port_in_j).abs() < 1e-9);
    assert!(last.corners.iter().all(|c| c.link_port_work_j != 0.0));
    let max = max_abs_error(&s);
    println!("driven links: port work {port:.2} J, max |E_err| {max:.3e} J, max link angle {max_theta:.3} rad");
    assert!(max < 0.1, "max |E_err| = {max} J");
}

#[test]
fn unpowered_links_revert_to_zero_and_friction_is_booked() {
    let p = preset();
    let m = maneuver("m1");
    // 0.5 s of torque pushes the links to a rotation, then the drives die.
    let drive = |t: f64| if t < 0.5 { [LinkDrive::Torque(40.0); 4] } else { [LinkDrive::Unpowered; 4] };
    let s = run(&p, &m, 5.0, drive);
    let at_release = s.iter().find(|o| o.t_s >= 0.5).unwrap();
    assert!(at_release.corners[0].link_angle_rad > 0.3, "pushed to {}", at_release.corners[0].link_angle_rad);
    let last = s.last().unwrap();
    for c in &last.corners {
        assert!(c.link_angle_rad.abs() < 0.05, "reverted to {}", c.link_angle_rad);
    }
    assert!(last.energy.unpowered_link_friction_out_j > 0.0);
    let max = max_abs_error(&s);
    println!("unpowered reversion: max |E_err| {max:.3e} J, friction {:.3} J", last.energy.unpowered_link_friction_out_j);
    assert!(max < 0.1, "max |E_err| = {max} J");
}
