//! The computed static equilibrium: Table I loads, no motion when left
//! alone, the same at speed (manoeuvre 2 starts at 50 km/h), and the
//! errors of impossible geometry.

mod common;

use common::*;
use savgs_config::Corner;
use savgs_plant::{LinkDrive, Plant, PlantError, PlantInput};

#[test]
fn static_corner_loads_match_43_57() {
    let p = preset();
    let plant = Plant::new(&p, &maneuver("m1")).unwrap();
    let o = plant.output();
    let loads: Vec<f64> = o.corners.iter().map(|c| c.tire_load_n).collect();
    let total: f64 = loads.iter().sum();
    let mg = p.vehicle.total_mass_kg * p.vehicle.gravity_mps2;
    assert!((total - mg).abs() / mg < 1e-9, "total load {total} vs {mg}");
    let front = (loads[0] + loads[1]) / total;
    println!("front share {:.5}", front);
    assert!((front - 0.43).abs() / 0.43 < 0.005, "front share {front}");
    assert!(((1.0 - front) - 0.57).abs() / 0.57 < 0.005);
    assert!((loads[0] - loads[1]).abs() < 1e-6 && (loads[2] - loads[3]).abs() < 1e-6);
    for c in Corner::ALL {
        let ir = o.corners[c as usize].installation_ratio;
        assert!((ir - 0.56).abs() <= 0.01, "{c}: installation ratio {ir}");
        assert_eq!(o.corners[c as usize].link_angle_rad, 0.0);
    }
    assert_eq!(o.step, 0);
    assert_eq!(o.t_s, 0.0);
}

#[test]
fn equilibrium_is_an_equilibrium_at_rest_and_at_speed() {
    let p = preset();
    for name in ["m1", "m2"] {
        let m = maneuver(name);
        // Lead-in only: the reference is constant.
        let s = run(&p, &m, 0.5, locked);
        let first = &s[0];
        assert!((first.chassis.speed_mps - m.start_speed_mps).abs() < 1e-9);
        for o in &s {
            // At speed the equilibrium itself pitches and heaves (aero, drive).
            assert!(
                (o.chassis.pitch_rad - first.chassis.pitch_rad).abs() < 1e-6,
                "{name}: pitch drifts by {}",
                o.chassis.pitch_rad - first.chassis.pitch_rad
            );
            assert!(
                (o.chassis.heave_m - first.chassis.heave_m).abs() < 1e-6,
                "{name}: heave drifts by {}",
                o.chassis.heave_m - first.chassis.heave_m
            );
            assert!((o.chassis.speed_mps - m.start_speed_mps).abs() < 1e-3, "{name}: speed {}", o.chassis.speed_mps);
            assert!(o.chassis.ax_mps2.abs() < 1e-2, "{name}: a_x {}", o.chassis.ax_mps2);
        }
    }
}

#[test]
fn a_link_too_long_for_its_strut_is_refused_with_its_key() {
    let mut p = preset();
    p.actuator.link_length_front_m = 0.3;
    let err = Plant::new(&p, &maneuver("m1")).unwrap_err();
    assert!(matches!(err, PlantError::Geometry { .. }));
    assert!(err.to_string().contains("link_length_front_mm"), "{err}");
}

#[test]
fn determinism_two_runs_are_bit_identical() {
    let p = preset();
    let m = maneuver("m2");
    let a = run(&p, &m, 1.5, |t| [LinkDrive::Torque(50.0 * t), LinkDrive::Unpowered, LinkDrive::Locked, LinkDrive::Torque(-20.0)]);
    let b = run(&p, &m, 1.5, |t| [LinkDrive::Torque(50.0 * t), LinkDrive::Unpowered, LinkDrive::Locked, LinkDrive::Torque(-20.0)]);
    assert_eq!(a, b);
    let _ = PlantInput { links: [LinkDrive::Locked; 4] };
}
