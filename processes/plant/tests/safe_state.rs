//! The safe state's design (docs/safe-state.md): the link alone about
//! rotation 0, released from Sat A. `-- --nocapture` prints the note's
//! figures.

mod common;

use common::*;
use savgs_plant::safe_state::{largest_resistance_without_overshoot, sweep, LinkAlone, SafeCircuit, SETTLE_BAND_RAD};
use savgs_plant::Plant;

const SAT_A_RAD: f64 = 170.0 * std::f64::consts::PI / 180.0;

/// The E12 resistor values of one decade times `decade`.
fn e12(decade: f64) -> impl Iterator<Item = f64> {
    [1.0, 1.2, 1.5, 1.8, 2.2, 2.7, 3.3, 3.9, 4.7, 5.6, 6.8, 8.2].into_iter().map(move |v| v * decade)
}

/// The preset's braking resistor is the largest E12 value at which the
/// link released from Sat A does not pass its equilibrium, front and rear,
/// at the static load and under the full load transfer of manoeuvre 1
/// (front in the 1.1 g braking, rear in the 0.44 g acceleration); it is
/// also the E12 value nearest to critical damping of the linearised link at
/// the static load. The link settles within 0.6 s loaded, 0.7 s static.
#[test]
fn the_braking_resistor_damps_the_link_critically() {
    let p = preset();
    let plant = Plant::new(&p, &maneuver("m1")).unwrap();
    let model = plant.model();
    let circuit = SafeCircuit::from_actuator(&p.actuator);
    let veh = &p.vehicle;
    let transfer = |a_g: f64| veh.total_mass_kg * a_g * veh.gravity_mps2 * veh.com_height_m / veh.wheelbase_m / 2.0;
    let axle_load = |front: bool| {
        let share = if front { veh.front_weight_fraction } else { 1.0 - veh.front_weight_fraction };
        share * veh.total_mass_kg * veh.gravity_mps2 / 2.0
    };
    println!(
        "open phases: c {:.3} N m s/rad; short circuit: c {:.1} N m s/rad, tau_e {:.2} ms",
        circuit.with_resistance(None).damping_nm_s_per_rad(),
        circuit.with_resistance(Some(0.0)).damping_nm_s_per_rad(),
        circuit.with_resistance(Some(0.0)).time_constant_s() * 1e3
    );
    let per_ohm = circuit.with_resistance(Some(17.5)).damping_nm_s_per_rad() - circuit.with_resistance(Some(18.5)).damping_nm_s_per_rad();
    println!(
        "damping per ohm at 18 ohm: {per_ohm:.3} N m s/rad; at the preset's {} ohm c = {:.3} N m s/rad, tau_e {:.3} ms",
        p.actuator.braking_resistance_ohm,
        circuit.damping_nm_s_per_rad(),
        circuit.time_constant_s() * 1e3
    );
    let mut r_limit = f64::INFINITY;
    for (name, c, a_g) in [("front", 0usize, 1.1), ("rear", 2, 0.435)] {
        let link = LinkAlone::at_static_equilibrium(model, c);
        let k0 = link.stiffness_nm_per_rad();
        let c_crit = link.critical_damping_nm_s_per_rad();
        let r_crit = circuit.resistance_for_damping(c_crit).unwrap();
        let nearest = e12(1.0).chain(e12(10.0)).min_by(|a, b| (a - r_crit).abs().total_cmp(&(b - r_crit).abs())).unwrap();
        println!(
            "{name}: J_eff {:.4} kg m2, F_SD {:.0} N, K0 {:.2} N m/rad, w_n {:.2} rad/s, c_crit {:.2} N m s/rad, R_e(c_crit) {r_crit:.2} ohm (E12 {nearest}), zeta at the preset {:.2}",
            link.inertia_kg_m2,
            link.strut_force_at_zero_n,
            k0,
            link.natural_frequency_rad_s(),
            c_crit,
            circuit.damping_nm_s_per_rad() / c_crit
        );
        assert_eq!(nearest, p.actuator.braking_resistance_ohm, "{name}: R_e for critical damping {r_crit} ohm");
        let deg = [170.0, 150.0, 120.0, 90.0, 60.0, 30.0, 10.0];
        let curve: Vec<String> = deg.iter().map(|d| format!("{d}: {:.1}", -link.restoring_torque(f64::to_radians(*d)))).collect();
        println!("  restoring torque [N m] by rotation [deg]: {}", curve.join(", "));
        let f = link.strut_force_at_zero_n;
        let heavy = LinkAlone { strut_force_at_zero_n: f * (1.0 + transfer(a_g) / axle_load(c < 2)), ..link.clone() };
        let held = link.with_series_stiffness(LinkAlone::held_body_stiffness(model, c, link.th_lw), f, 0.0);
        for (load, l) in [("static", &link), ("loaded", &heavy), ("static, body held", &held)] {
            let row: Vec<String> = [None, Some(0.0), Some(p.actuator.braking_resistance_ohm)]
                .into_iter()
                .map(|r| {
                    let ret = l.release(&circuit.with_resistance(r), SAT_A_RAD, 1e-4, 3.0);
                    format!("R_e {r:?}: min {:.2} deg, settle {:?} s", ret.min_rad().to_degrees(), ret.settle_s(0.0, SETTLE_BAND_RAD))
                })
                .collect();
            println!(
                "  {load} (F_SD {:.0} N, K0 {:.1}, zeta {:.2}): {}",
                l.strut_force_at_zero_n,
                l.stiffness_nm_per_rad(),
                circuit.damping_nm_s_per_rad() / l.critical_damping_nm_s_per_rad(),
                row.join("; ")
            );
        }
        for (l, limit) in [(&link, 0.7), (&heavy, 0.6)] {
            let ret = l.release(&circuit, SAT_A_RAD, 1e-4, 3.0);
            assert!(
                ret.min_rad() > l.equilibrium_rad() - 0.01f64.to_radians(),
                "{name}: passed the equilibrium, to {} deg",
                ret.min_rad().to_degrees()
            );
            let settle = ret.settle_s(0.0, SETTLE_BAND_RAD).unwrap();
            assert!(settle < limit, "{name}: settled after {settle} s");
        }
        let grid: Vec<f64> = (0..=8).map(|i| 5.0 * i as f64).collect();
        let sw: Vec<String> = sweep(&link, &circuit, SAT_A_RAD, &grid)
            .iter()
            .map(|c| format!("{}: {:.2} deg past, {:?} s", c.resistance_ohm, c.overshoot_rad.to_degrees(), c.settle_s))
            .collect();
        println!("  sweep from Sat A, static: {}", sw.join("; "));
        for (load, l) in [("static", &link), ("loaded", &heavy)] {
            let r = largest_resistance_without_overshoot(l, &circuit, SAT_A_RAD, 40.0).unwrap();
            println!("  largest R_e without passing the equilibrium, {load}: {r:.1} ohm");
            r_limit = r_limit.min(r);
        }
    }
    let chosen = e12(1.0).chain(e12(10.0)).filter(|&r| r <= r_limit).last().unwrap();
    println!("largest E12 value at or below {r_limit:.1} ohm: {chosen} ohm");
    assert_eq!(chosen, p.actuator.braking_resistance_ohm);
}
