//! compare_logs finds a single flipped bit and names stream, column, step and values.

use std::path::Path;

use savgs_ipc_types::{DriveSample, Header, SenderId, Value};
use savgs_logger::{compare_logs, Difference, Log};

use crate::common::{config, plant, TempDir};

fn drive(step: u64) -> DriveSample {
    let mut d = DriveSample { header: Header::new(SenderId::DriveFL, 1, step, step as f64 * 1e-3), ..Default::default() };
    d.period.link_torque_nm = (step as f64 * 0.01).sin() * 50.0;
    d.limit_flags = (step % 7) as u32;
    d.period.i_q_a = step as f64 * 0.5;
    d
}

/// Writes a log of plant and drive-FL streams; `edit` may change a sample
/// before it is written, and return false to skip it.
fn write(dir: &Path, mut edit: impl FnMut(u64, &mut savgs_ipc_types::PlantSample, &mut DriveSample) -> bool) {
    let mut log = Log::open(dir, config(300, Some(1000), 1)).unwrap();
    let p = log.add::<savgs_ipc_types::PlantSample>("plant").unwrap();
    let d = log.add::<DriveSample>("drive-FL").unwrap();
    for step in 0..1000 {
        let (mut ps, mut ds) = (plant(step), drive(step));
        if edit(step, &mut ps, &mut ds) {
            log.append(p, &ps).unwrap();
            log.append(d, &ds).unwrap();
        }
    }
    log.finish().unwrap();
}

#[test]
fn identical_runs_compare_equal_despite_wall_clock_columns() {
    let tmp = TempDir::new("cmp-equal");
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    write(&a, |_, _, _| true);
    // send_time_ns is a wall-clock column: it differs and must not matter.
    write(&b, |step, p, d| {
        p.header.send_time_ns ^= 0xffff;
        d.header.send_time_ns = step * 7;
        true
    });
    assert_eq!(compare_logs(&a, &b), Ok(()));
}

#[test]
fn one_flipped_bit_is_found_and_named() {
    let tmp = TempDir::new("cmp-bit");
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    write(&a, |_, _, _| true);
    write(&b, |step, p, _| {
        if step == 777 {
            p.tire_load_n[3] = f64::from_bits(p.tire_load_n[3].to_bits() ^ 1);
        }
        true
    });
    let d = compare_logs(&a, &b).unwrap_err();
    let Difference::Value { stream, column, step, a: Value::F64(va), b: Value::F64(vb) } = &d else {
        panic!("{d}");
    };
    assert_eq!((stream.as_str(), column.as_str(), *step), ("plant", "tire_load_rr_n", 777));
    assert_eq!(va.to_bits() ^ vb.to_bits(), 1);
    assert_eq!(va.to_bits(), plant(777).tire_load_n[3].to_bits());
    let text = d.to_string();
    assert!(text.contains("plant") && text.contains("tire_load_rr_n") && text.contains("777"), "{text}");
    // Symmetric: comparing the other way round names the same place.
    assert!(matches!(compare_logs(&b, &a), Err(Difference::Value { step: 777, .. })));
}

#[test]
fn negative_zero_and_a_bool_are_differences() {
    let tmp = TempDir::new("cmp-zero");
    let (a, b, c) = (tmp.path().join("a"), tmp.path().join("b"), tmp.path().join("c"));
    write(&a, |_, p, _| {
        p.chassis.brake = 0.0;
        true
    });
    write(&b, |step, p, _| {
        p.chassis.brake = if step == 5 { -0.0 } else { 0.0 };
        true
    });
    write(&c, |step, p, d| {
        p.chassis.brake = 0.0;
        if step == 600 {
            d.limit_flags ^= savgs_ipc_types::limit::POWER;
        }
        true
    });
    assert!(matches!(compare_logs(&a, &b), Err(Difference::Value { ref column, step: 5, .. }) if column == "brake"));
    // The first differing column of drive-FL at step 600 is the raw flag word.
    let d = compare_logs(&a, &c).unwrap_err();
    assert!(matches!(&d, Difference::Value { stream, column, step: 600, .. } if stream == "drive-FL" && column == "limit_flags"), "{d}");
}

#[test]
fn a_missing_step_or_stream_is_a_difference() {
    let tmp = TempDir::new("cmp-missing");
    let (a, b, c) = (tmp.path().join("a"), tmp.path().join("b"), tmp.path().join("c"));
    write(&a, |_, _, _| true);
    write(&b, |step, _, _| step != 450);
    let d = compare_logs(&a, &b).unwrap_err();
    assert!(matches!(&d, Difference::MissingStep { stream, step: 450, missing_in } if stream == "drive-FL" && missing_in == &b), "{d}");
    std::fs::create_dir_all(&c).unwrap();
    let mut log = Log::open(&c, config(300, Some(1000), 1)).unwrap();
    let p = log.add::<savgs_ipc_types::PlantSample>("plant").unwrap();
    for step in 0..1000 {
        log.append(p, &plant(step)).unwrap();
    }
    log.finish().unwrap();
    let d = compare_logs(&a, &c).unwrap_err();
    assert!(matches!(&d, Difference::MissingStream { stream, .. } if stream == "drive-FL"), "{d}");
}
