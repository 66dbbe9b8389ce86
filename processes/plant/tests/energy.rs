//! Energy books: convergence with the step size, driven links with the port
//! work counted, unpowered links reverting to rotation 0.

mod common;

use common::*;
use savgs_plant::LinkDrive;
use std::f64::consts::PI;

/// RK4: halving the step divides the truncation error by ~16. Coarse steps
/// (1, 2, 4 substeps per 1 ms period) keep the error far above rounding.
/// At a 1 ms step the preset's brake band (0.2 rad/s) is past RK4's
/// stability limit even for the 0.2 pedal that holds the car at the start
/// (|lambda| h = 2.79). This test is about the integrator's order, so it
/// widens the band to 1 rad/s, which all three steps hold at that pedal
/// (|lambda| h <= 0.56). It sets the substeps on the loaded preset; the
/// loader, which checks a full pedal, would refuse 1 substep even with the
/// wider band (|lambda| h = 2.79).
#[test]
fn energy_error_shrinks_with_the_integrator_order() {
    let m = maneuver("m1");
    let mut errors = Vec::new();
    for substeps in [1u32, 2, 4] {
        let mut p = preset();
        p.sim.plant_substeps = substeps;
        p.vehicle.brakes.smoothing_rad_s = 1.0;
        let s = run(&p, &m, 4.0, locked);
        errors.push(max_abs_error(&s));
    }
    println!("max |E_err| at 1, 2, 4 substeps: {errors:?}; ratios {:.1} {:.1}", errors[0] / errors[1], errors[1] / errors[2]);
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(ratio > 8.0 && ratio < 40.0, "ratio {ratio} not fourth order: {errors:?}");
    }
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
