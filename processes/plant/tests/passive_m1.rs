//! Passive manoeuvre 1 (all links Locked): 0-100 km/h, braking, pitch,
//! energy books. One run shared by the tests (about 3 s in release).

mod common;

use common::*;
use savgs_config::maneuver::Phase;
use savgs_plant::PlantOutput;
use std::sync::OnceLock;

fn m1() -> &'static Vec<PlantOutput> {
    static RUN: OnceLock<Vec<PlantOutput>> = OnceLock::new();
    RUN.get_or_init(|| {
        let m = maneuver("m1");
        run(&preset(), &m, m.duration(), locked)
    })
}

#[test]
fn m1_zero_to_100_kmh_takes_6_5_s() {
    let m = maneuver("m1");
    let t_start = m.phase_bounds(Phase::Accelerate).0;
    let hit = m1().iter().find(|o| o.chassis.speed_mps >= 100.0 / 3.6).expect("reaches 100 km/h");
    let t = hit.t_s - t_start;
    println!("0-100 km/h in {t:.4} s");
    assert!((t - 6.5).abs() <= 0.1, "0-100 km/h in {t:.3} s");
}

#[test]
fn m1_braking_averages_1_1_g_and_the_car_comes_to_rest() {
    let m = maneuver("m1");
    let t_brake = m.phase_bounds(Phase::Brake).0;
    let s = m1();
    let i0 = s.iter().position(|o| o.t_s >= t_brake).unwrap();
    let v0 = s[i0].chassis.speed_mps;
    let rest = s[i0..].iter().find(|o| o.chassis.speed_mps <= 0.01).expect("comes to rest");
    let g = preset().vehicle.gravity_mps2;
    let avg = v0 / (rest.t_s - s[i0].t_s) / g;
    println!("braking average {avg:.4} g over {:.3} s", rest.t_s - s[i0].t_s);
    assert!((avg - 1.1).abs() <= 0.03, "braking average {avg:.4} g");
    let last = s.last().unwrap();
    assert!(last.chassis.speed_mps.abs() < 0.01, "at rest at the end: {} m/s", last.chassis.speed_mps);
    for c in &last.corners {
        assert!(c.wheel_speed_rad_s.abs() < 0.05);
    }
}

/// Hand load-transfer estimate of the steady pitch while accelerating at a:
///
/// * Load transfer from front to rear axle: dF = m a h / L (whole car).
/// * Front (no drive force, RWD): the springs carry the whole dF, so each
///   front wheel centre drops by dF/2 / k_wf relative to the body and the
///   tire extends dF/2 / k_t: the body rises dF/2 (1/k_wf + 1/k_t), with
///   wheel rate k_wf = k_spring IR^2.
/// * Rear: the drive torque is reacted by the chassis (differential), the
///   force acts at the wheel centre, whose side-view path has slope
///   tan(beta_r): anti-squat AS = tan(beta_r) L / h of dF goes through the
///   wishbones, (1 - AS) dF through the springs; the tires take all of it:
///   the body drops (1 - AS) dF/2 / k_wr + dF/2 / k_t.
/// * Pitch (nose-up) = (front rise + rear drop) / L.
#[test]
fn m1_steady_acceleration_pitch_matches_hand_estimate() {
    let p = preset();
    let v = &p.vehicle;
    let s = m1();
    let window: Vec<&PlantOutput> = s.iter().filter(|o| o.t_s >= 3.0 && o.t_s <= 6.0).collect();
    let a = window.iter().map(|o| o.chassis.ax_mps2).sum::<f64>() / window.len() as f64;
    let pitch = window.iter().map(|o| o.chassis.pitch_rad).sum::<f64>() / window.len() as f64;
    let (m, h, l) = (v.total_mass_kg, v.com_height_m, v.wheelbase_m);
    let ir = 0.56;
    let k_wf = v.front.spring_stiffness_n_per_m * ir * ir;
    let k_wr = v.rear.spring_stiffness_n_per_m * ir * ir;
    let k_t = v.tire.radial_stiffness_n_per_m;
    let df = m * a * h / l;
    let anti_squat = (-v.rear.side_view_angle_rad).tan() * l / h;
    let front_rise = df / 2.0 * (1.0 / k_wf + 1.0 / k_t);
    let rear_drop = (1.0 - anti_squat) * df / 2.0 / k_wr + df / 2.0 / k_t;
    let estimate = (front_rise + rear_drop) / l;
    let rel = (pitch - estimate).abs() / estimate;
    println!(
        "pitch {:.4} deg vs estimate {:.4} deg ({:.1} %), a = {a:.3}, anti-squat {anti_squat:.3}",
        pitch.to_degrees(),
        estimate.to_degrees(),
        rel * 100.0
    );
    assert!(pitch > 0.0, "nose-up while accelerating");
    assert!(rel <= 0.15, "pitch {:.4} deg vs estimate {:.4} deg ({:.1} %), a = {a:.3}", pitch.to_degrees(), estimate.to_degrees(), rel * 100.0);
}

#[test]
fn m1_energy_books_close() {
    let s = m1();
    let last = s.last().unwrap();
    let e_in = last.energy.engine_in_j + last.energy.link_port_in_j;
    assert!(e_in > 700e3, "energy in {e_in:.0} J");
    let max = max_abs_error(s);
    println!("energy in {e_in:.0} J, max |E_err| = {max:.3e} J");
    assert!(max < 3.0, "max |E_err| = {max:.3e} J");
    // Every term is there and has the right sign.
    let e = &last.energy;
    for (name, v) in [
        ("aero", e.aero_out_j),
        ("slip", e.tire_slip_out_j),
        ("damper", e.strut_damper_out_j),
        ("brakes", e.brakes_out_j),
        ("rolling", e.tire_rolling_out_j),
        ("tire damping", e.tire_radial_damping_out_j),
    ] {
        assert!(v > 0.0, "{name} out {v}");
    }
    assert!(e.brakes_out_j > 0.5 * e_in, "brakes dissipate most of the kinetic energy");
    assert_eq!(e.link_port_in_j, 0.0);
}

#[test]
fn m1_pitches_nose_down_while_braking_and_clearance_moves() {
    let s = m1();
    let min_pitch = s.iter().map(|o| o.chassis.pitch_rad).fold(f64::MAX, f64::min);
    assert!(min_pitch < -0.01, "braking pitch {min_pitch}");
    let first = &s[0];
    let front_min = s.iter().map(|o| o.chassis.clearance_front_m).fold(f64::MAX, f64::min);
    assert!(front_min < first.chassis.clearance_front_m - 0.03, "the splitter drops while braking");
    assert!((first.chassis.clearance_front_m - preset().vehicle.clearance.front_end_m).abs() < 1e-9);
}
