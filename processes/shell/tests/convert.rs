//! The conversions of `savgs_shell::convert` (the code the process binaries
//! and the in-process runner call), and the property they exist for: a
//! lock-step run of the real processes with the real physics gives bit for
//! bit the samples of the same exchange computed in one process.

mod common;

use common::*;
use savgs_config::maneuver::ActuatorEnvelope;
use savgs_config::{Corner, Maneuver, Preset, Suspension};
use savgs_drive::{DriveEnergy, DriveOutput, DrivePeriod, LimitFlags};
use savgs_ipc_types::{limit, Columns, DriveSample, PlantSample, ReferenceSample, SenderId, Value};
use savgs_plant::{ChassisState, CornerOutput, LinkDrive, PlantEnergy, PlantOutput};
use savgs_shell::convert::drive::{drive_input, drive_sample, DriveActor};
use savgs_shell::convert::plant::{link_code, plant_input, plant_sample};
use savgs_shell::convert::supervisor::{reference_sample, supervisor_input};
use savgs_shell::protocol::{finish_drive_sample, finish_plant_sample, finish_reference_sample, initial_links, DriveModel, ReferenceLine};
use savgs_supervisor::SupervisorOutput;
use std::collections::BTreeMap;
use std::time::Duration;

/// A counter handing out distinct values, to see where each field lands.
struct Distinct(f64);
impl Distinct {
    fn next(&mut self) -> f64 {
        self.0 += 1.0;
        self.0
    }
}

/// Every f64 value of `sample`'s columns named, by value.
fn f64_columns<T: Columns>(sample: &T) -> BTreeMap<u64, Vec<&'static str>> {
    let mut v = Vec::new();
    sample.values(&mut v);
    let mut m: BTreeMap<u64, Vec<&'static str>> = BTreeMap::new();
    for (c, v) in T::columns().iter().zip(v) {
        if let Value::F64(x) = v {
            m.entry(x.to_bits()).or_default().push(c.name);
        }
    }
    m
}

fn plant_output() -> PlantOutput {
    let mut d = Distinct(0.0);
    let mut corner = || CornerOutput {
        link_angle_rad: d.next(),
        link_speed_rad_s: d.next(),
        link_accel_rad_s2: d.next(),
        strut_force_n: d.next(),
        strut_length_m: d.next(),
        tire_load_n: d.next(),
        wishbone_angle_rad: d.next(),
        wheel_speed_rad_s: d.next(),
        tire_fx_n: d.next(),
        installation_ratio: d.next(),
        link_port_work_j: d.next(),
    };
    let corners = [corner(), corner(), corner(), corner()];
    let mut d = Distinct(1000.0);
    PlantOutput {
        step: 7,
        t_s: d.next(),
        chassis: ChassisState {
            speed_mps: d.next(),
            speed_ref_mps: d.next(),
            ax_mps2: d.next(),
            pitch_rad: d.next(),
            pitch_rate_rad_s: d.next(),
            roll_rad: d.next(),
            heave_m: d.next(),
            clearance_front_m: d.next(),
            clearance_rear_m: d.next(),
            clearance_front_axle_m: d.next(),
            clearance_rear_axle_m: d.next(),
            throttle: d.next(),
            brake: d.next(),
        },
        corners,
        energy: PlantEnergy {
            engine_in_j: d.next(),
            link_port_in_j: d.next(),
            aero_out_j: d.next(),
            tire_slip_out_j: d.next(),
            strut_damper_out_j: d.next(),
            tire_radial_damping_out_j: d.next(),
            differential_out_j: d.next(),
            brakes_out_j: d.next(),
            unpowered_link_friction_out_j: d.next(),
            tire_rolling_out_j: d.next(),
            link_lock_out_j: d.next(),
            kinetic_j: d.next(),
            gravitational_j: d.next(),
            spring_j: d.next(),
            error_j: d.next(),
        },
    }
}

#[test]
fn plant_output_lands_in_one_column_each() {
    let out = plant_output();
    let s = plant_sample(&out);
    assert_eq!(s.header.step, 7);
    assert_eq!(s.header.sim_time_s, out.t_s);
    let cols = f64_columns(&s);
    // 44 corner values + 13 scalars + 15 energy terms + the time, each once.
    for v in (1..=44).map(|i| i as f64).chain((1001..=1029).map(|i| i as f64)) {
        let names = cols.get(&v.to_bits()).unwrap_or_else(|| panic!("value {v} lost"));
        assert_eq!(names.len(), 1, "value {v} in {names:?}");
    }
    let at = |name: &str| cols.iter().find(|(_, n)| n.contains(&name)).map(|(b, _)| f64::from_bits(*b)).unwrap();
    assert_eq!(at("tire_load_rl_n"), out.corners[2].tire_load_n);
    assert_eq!(at("link_angle_fr_rad"), out.corners[1].link_angle_rad);
    assert_eq!(at("installation_ratio_rr"), out.corners[3].installation_ratio);
    assert_eq!(at("energy_tire_rolling_out_j"), out.energy.tire_rolling_out_j);
    assert_eq!(at("clearance_rear_axle_m"), out.chassis.clearance_rear_axle_m);
    assert_eq!(at("pitch_rate_rad_s"), out.chassis.pitch_rate_rad_s);
}

#[test]
fn links_and_plant_input() {
    assert_eq!(link_code(LinkDrive::Locked), (savgs_ipc_types::LINK_LOCKED, 0.0));
    assert_eq!(link_code(LinkDrive::Torque(3.5)), (savgs_ipc_types::LINK_TORQUE, 3.5));
    assert_eq!(link_code(LinkDrive::Unpowered), (savgs_ipc_types::LINK_UNPOWERED, 0.0));
    let input = plant_input(&[LinkDrive::Locked, LinkDrive::Torque(-1.0), LinkDrive::Unpowered, LinkDrive::Torque(2.0)]);
    assert_eq!(input.links, [LinkDrive::Locked, LinkDrive::Torque(-1.0), LinkDrive::Unpowered, LinkDrive::Torque(2.0)]);
    let mut s = plant_sample(&plant_output());
    finish_plant_sample(&mut s, 3, &[LinkDrive::Locked, LinkDrive::Torque(-1.0), LinkDrive::Unpowered, LinkDrive::Torque(2.0)], &[0, 2, 0, 1], false);
    assert_eq!(s.link_drive, [0, 1, 2, 1]);
    assert_eq!(s.link_torque_nm, [0.0, -1.0, 0.0, 2.0]);
    assert_eq!(s.drive_incarnation, [0, 2, 0, 1]);
    assert_eq!(s.reference_valid, 0);
    assert_eq!((s.header.sender, s.header.incarnation), (SenderId::Plant as u32, 3));
}

#[test]
fn drive_output_lands_in_one_column_each() {
    let mut d = Distinct(0.0);
    let out = DriveOutput {
        limits: LimitFlags(limit::VOLTAGE | limit::B_WINDUP),
        period: DrivePeriod {
            link_torque_nm: d.next(),
            reference_used_rad: d.next(),
            i_d_a: d.next(),
            i_q_a: d.next(),
            i_dm_a: d.next(),
            i_qm_a: d.next(),
            v_d_v: d.next(),
            v_q_v: d.next(),
            modulation: d.next(),
            dc_power_w: d.next(),
            bridge_loss_w: d.next(),
            copper_loss_w: d.next(),
            core_loss_w: d.next(),
            stray_loss_w: d.next(),
            mechanical_loss_w: d.next(),
            gearbox_loss_w: d.next(),
            rotor_speed_rad_s: d.next(),
            energy: DriveEnergy {
                dc_in_j: d.next(),
                link_work_out_j: d.next(),
                bridge_loss_j: d.next(),
                copper_loss_j: d.next(),
                core_loss_j: d.next(),
                stray_loss_j: d.next(),
                mechanical_loss_j: d.next(),
                gearbox_loss_j: d.next(),
                magnetic_j: d.next(),
                error_j: d.next(),
            },
            modulation_max: d.next(),
            link_power_w: d.next(),
            i_qm_ref_a: d.next(),
            current_limit_a: d.next(),
            link_torque_limit_nm: d.next(),
        },
    };
    let mut s = drive_sample(&out);
    let mut p = PlantSample::default();
    p.header.step = 42;
    p.header.sim_time_s = 0.042;
    finish_drive_sample(&mut s, &p, Corner::RearLeft as usize, 2, Some(100.5));
    let cols = f64_columns(&s);
    for v in 1..=32 {
        let names = cols.get(&(v as f64).to_bits()).unwrap_or_else(|| panic!("value {v} lost"));
        assert_eq!(names.len(), 1, "value {v} in {names:?}");
    }
    assert_eq!(s.limit_flags, limit::VOLTAGE | limit::B_WINDUP);
    assert_eq!((s.corner, s.header.step, s.header.incarnation), (2, 42, 2));
    assert_eq!(s.header.sender, SenderId::DriveRL as u32);
    assert_eq!((s.reference_valid, s.reference_in_rad), (1, 100.5));
    assert_eq!(s.header.sim_time_s, 0.042);
    assert_eq!(s.period.energy.magnetic_j, out.period.energy.magnetic_j);
    assert_eq!(s.period.link_torque_limit_nm, out.period.link_torque_limit_nm);
}

#[test]
fn inputs_take_their_corner() {
    let s = plant_sample(&plant_output());
    let i = drive_input(&s, Corner::FrontRight, None, ActuatorEnvelope::Continuous);
    let o = plant_output();
    assert_eq!(i.link_angle_rad, o.corners[1].link_angle_rad);
    assert_eq!(i.link_speed_rad_s, o.corners[1].link_speed_rad_s);
    assert_eq!(i.link_accel_rad_s2, o.corners[1].link_accel_rad_s2);
    assert_eq!(i.ax_mps2, o.chassis.ax_mps2);
    assert_eq!(i.reference_rad, None);
    assert_eq!(i.envelope, ActuatorEnvelope::Continuous);
    let si = supervisor_input(&s);
    assert_eq!(si.pitch_rad, o.chassis.pitch_rad);
    assert_eq!(si.pitch_rate_rad_s, o.chassis.pitch_rate_rad_s);
    assert_eq!(si.ax_mps2, o.chassis.ax_mps2);
    assert_eq!(si.link_angle_rad, o.corners.map(|c| c.link_angle_rad));
    let out = SupervisorOutput { reference_rad: [1.0, 2.0, 3.0, 4.0], blend_rad: [5.0, 6.0, 7.0, 8.0], delta_rad: [9.0, 10.0, 11.0, 12.0] };
    let mut r = reference_sample(&out);
    finish_reference_sample(&mut r, &s, 1);
    assert_eq!((r.reference_rad, r.blend_rad, r.delta_rad), (out.reference_rad, out.blend_rad, out.delta_rad));
    assert_eq!((r.header.step, r.header.sender), (7, SenderId::Supervisor as u32));
}

/// The lock-step exchange computed in one process, with the same
/// conversions and protocol pieces as the process loops (what the
/// in-process runner must do to match a pipeline run bit for bit).
fn in_process(preset: &Preset, maneuver: &Maneuver, case: Suspension, steps: u64) -> (Vec<PlantSample>, Vec<[DriveSample; 4]>, Vec<ReferenceSample>) {
    let dt = 1.0 / preset.sim.actuator_rate_hz;
    let mut plant = savgs_plant::Plant::new(preset, maneuver).unwrap();
    let mut sup = savgs_supervisor::Supervisor::new(&preset.control, case.uses_offset(), dt);
    let mut line = ReferenceLine::new(preset.sim.supervisor_delay_steps);
    let mut links = initial_links(case);
    let mut inc = [0u32; 4];
    let mut ps = plant_sample(&plant.output());
    finish_plant_sample(&mut ps, 1, &links, &inc, true);
    let mut drives: Vec<DriveActor> = Corner::ALL.iter().map(|c| DriveActor::new(preset, *c, maneuver.actuator_envelope, &ps).unwrap()).collect();
    let (mut p_out, mut d_out, mut r_out) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..=steps {
        p_out.push(ps);
        let mut rs = reference_sample(&sup.step(&supervisor_input(&ps)));
        finish_reference_sample(&mut rs, &ps, 1);
        line.push(rs);
        r_out.push(rs);
        let mut ds = [DriveSample::default(); 4];
        for (c, d) in drives.iter_mut().enumerate() {
            let r = line.reference_for(k, c, ps.reference_valid != 0);
            ds[c] = d.step(&ps, r).unwrap();
            finish_drive_sample(&mut ds[c], &ps, c, 1, r);
        }
        d_out.push(ds);
        if k == steps {
            break;
        }
        links = ds.map(|d| LinkDrive::Torque(d.period.link_torque_nm));
        inc = [1; 4];
        ps = plant_sample(&plant.step(&plant_input(&links)));
        finish_plant_sample(&mut ps, 1, &links, &inc, true);
    }
    (p_out, d_out, r_out)
}

/// Deterministic columns, as bits.
fn det_bits<T: Columns>(s: &T) -> Vec<(&'static str, u64)> {
    let mut v = Vec::new();
    s.values(&mut v);
    T::columns()
        .iter()
        .zip(v)
        .filter(|(c, _)| c.deterministic)
        .map(|(c, v)| {
            let bits = match v {
                Value::F64(x) => x.to_bits(),
                Value::U64(x) => x,
                Value::U32(x) => x as u64,
                Value::Bool(b) => b as u64,
            };
            (c.name, bits)
        })
        .collect()
}

#[test]
fn lockstep_physics_run_is_bit_identical_to_in_process() {
    let steps = 300;
    let preset = Preset::load(&root().join(savgs_config::DEFAULT_PRESET_DIR)).unwrap();
    let maneuver = Maneuver::load(&root().join("config/maneuvers/m1.toml")).unwrap();
    let (p_ref, d_ref, r_ref) = in_process(&preset, &maneuver, Suspension::Savgs, steps);

    let mut run = Run::new("physics");
    run.spawn_all("lockstep", steps, false);
    run.ctl().wait_ready(&ALL, Duration::from_secs(60)).unwrap();
    let resources = savgs_shell::launch::RunResources::snapshot(&run.id).unwrap();
    run.ctl().start().unwrap();
    run.wait_finished(&ALL, Duration::from_secs(300));
    run.wait_exit_ok();
    let seen = &run.seen;
    assert_eq!(seen.plant.len(), p_ref.len(), "plant samples");
    for (a, b) in seen.plant.iter().zip(&p_ref) {
        assert_eq!(det_bits(a), det_bits(b), "plant step {}", b.header.step);
    }
    assert_eq!(seen.refs.len(), r_ref.len(), "reference samples");
    for (a, b) in seen.refs.iter().zip(&r_ref) {
        assert_eq!(det_bits(a), det_bits(b), "reference step {}", b.header.step);
    }
    for c in 0..4 {
        assert_eq!(seen.drives[c].len(), d_ref.len(), "drive {c} samples");
        for (a, b) in seen.drives[c].iter().zip(&d_ref) {
            assert_eq!(det_bits(a), det_bits(&b[c]), "drive {c} step {}", b[c].header.step);
        }
    }
    // The run did something: the links moved.
    assert!(p_ref.last().unwrap().link_angle_rad.iter().any(|a| *a != 0.0) || d_ref.iter().any(|d| d[0].period.link_torque_nm != 0.0));
    run.finish(resources);
}

/// Real-time mode with the real physics: every period is published once, in
/// order, and the run finishes (no timing is asserted).
#[test]
fn realtime_physics_run_finishes() {
    let steps = 500;
    let mut run = Run::new("rt-physics");
    run.spawn_all("realtime", steps, false);
    run.ctl().wait_ready(&ALL, Duration::from_secs(60)).unwrap();
    let resources = savgs_shell::launch::RunResources::snapshot(&run.id).unwrap();
    run.ctl().start().unwrap();
    run.wait_finished(&ALL, Duration::from_secs(120));
    run.wait_exit_ok();
    let ps = *run.ctl().latest(SenderId::Plant).unwrap();
    assert_eq!(ps.last_step, steps, "{}", savgs_shell::control::describe(&ps));
    let seen: Vec<u64> = run.seen.plant.iter().map(|s| s.header.step).collect();
    assert!(seen.windows(2).all(|w| w[1] > w[0]), "in order");
    assert!(run.seen.plant.iter().all(|s| s.chassis.pitch_rad.is_finite()));
    eprintln!("real-time physics: {}", savgs_shell::control::describe(&ps));
    run.finish(resources);
}
