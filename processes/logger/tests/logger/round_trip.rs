//! Many rows across several segments come back bit for bit, in step order.

use savgs_ipc_types::{Columns, PlantSample, Value};
use savgs_logger::{read_stream, Appended, ColumnData, Log, Manifest};

use crate::common::{config, files, plant, synthetic, TempDir, SYNTHETIC_COLUMNS};

fn assert_same_bits(column: &str, got: &ColumnData, want: &[Value]) {
    assert_eq!(got.len(), want.len(), "column {column}: row count");
    for (i, w) in want.iter().enumerate() {
        let g = got.get(i).expect("row");
        let same = match (g, *w) {
            (Value::F64(a), Value::F64(b)) => a.to_bits() == b.to_bits(),
            (a, b) => a == b,
        };
        assert!(same, "column {column}, row {i}: read {g:?}, wrote {w:?}");
    }
}

#[test]
fn synthetic_rows_round_trip_bit_exact_across_segments() {
    let tmp = TempDir::new("round-trip");
    let rows = 10_500u64;
    let mut log = Log::open(tmp.path(), config(1000, Some(rows), 1)).unwrap();
    let id = log.add_stream("synthetic", &SYNTHETIC_COLUMNS).unwrap();
    let mut closes = 0;
    for step in 0..rows {
        if log.append(id, &synthetic(step)).unwrap() == Appended::SegmentClosed {
            closes += 1;
        }
    }
    assert_eq!(closes, 10);
    let m = log.finish().unwrap();

    // 10 full segments and the 500-row last one, no partial left behind.
    let names = files(&tmp.path().join("synthetic"));
    assert_eq!(names.len(), 11, "{names:?}");
    assert!(names.iter().all(|n| n.ends_with(".parquet")), "{names:?}");
    assert_eq!(names[0], "synthetic-00000.parquet");
    assert_eq!(names[10], "synthetic-00010.parquet");
    assert!(files(&tmp.path().join(".partial")).is_empty());

    let table = read_stream(tmp.path(), "synthetic").unwrap();
    assert_eq!(table.rows(), rows as usize);
    assert_eq!(table.segments.len(), 11);
    let mut want: Vec<Vec<Value>> = vec![Vec::new(); SYNTHETIC_COLUMNS.len()];
    let mut row = Vec::new();
    for step in 0..rows {
        synthetic(step).values(&mut row);
        for (c, v) in row.iter().enumerate() {
            want[c].push(*v);
        }
    }
    for (c, col) in SYNTHETIC_COLUMNS.iter().enumerate() {
        let tc = table.column(col.name).unwrap();
        assert_eq!(tc.deterministic, col.deterministic, "{}", col.name);
        assert_same_bits(col.name, &tc.data, &want[c]);
    }

    // The manifest on disk is the one finish returned, and it accounts for every row.
    let on_disk = Manifest::read(tmp.path()).unwrap();
    let s = on_disk.stream("synthetic").unwrap();
    assert!(on_disk.finished);
    assert_eq!(on_disk.incarnations, vec![1]);
    assert_eq!((s.rows, s.recorded, s.expected, s.missing), (rows, rows, rows, 0));
    assert!(s.gaps.is_empty());
    assert_eq!(s.segments.len(), 11);
    assert_eq!(s.segments[10].rows, 500);
    assert_eq!((s.segments[10].first_step, s.segments[10].last_step), (10_000, 10_499));
    assert_eq!(s.columns.len(), SYNTHETIC_COLUMNS.len());
    assert_eq!(m.stream("synthetic").unwrap().rows, rows);
}

/// A finished log of 2 100 plant samples in segments of 700 rows.
fn plant_log(name: &str) -> TempDir {
    let tmp = TempDir::new(name);
    let mut log = Log::open(tmp.path(), config(700, Some(2100), 1)).unwrap();
    let id = log.add::<PlantSample>("plant").unwrap();
    for step in 0..2100 {
        log.append(id, &plant(step)).unwrap();
    }
    log.finish().unwrap();
    tmp
}

#[test]
fn plant_samples_round_trip_by_column_name() {
    let tmp = plant_log("plant");
    let t = read_stream(tmp.path(), "plant").unwrap();
    assert_eq!(t.columns.len(), PlantSample::columns().len());
    assert_eq!(t.steps(), (0..2100).collect::<Vec<u64>>().as_slice());
    let pitch = t.f64("pitch_rad").unwrap();
    let angle_rl = t.f64("link_angle_rl_rad").unwrap();
    let drive_fr = t.u32("link_drive_fr").unwrap();
    for step in 0..2100u64 {
        let p = plant(step);
        let i = step as usize;
        assert_eq!(pitch[i].to_bits(), p.chassis.pitch_rad.to_bits());
        assert_eq!(angle_rl[i].to_bits(), p.link_angle_rad[2].to_bits());
        assert_eq!(drive_fr[i], p.link_drive[1]);
    }
    assert!(!t.column("send_time_ns").unwrap().deterministic);
    assert!(t.column("pitch_rad").unwrap().deterministic);
}

#[test]
fn a_read_of_named_columns_gives_those_and_the_step_bit_for_bit() {
    let tmp = plant_log("columns");
    let full = read_stream(tmp.path(), "plant").unwrap();
    // Asked in another order than the stream's: they come in the stream's.
    let names = ["send_time_ns", "link_torque_fl_nm"];
    let some = savgs_logger::read_columns(tmp.path(), "plant", &names).unwrap();
    let got: Vec<&str> = some.columns.iter().map(|c| c.name.as_str()).collect();
    let want: Vec<&str> = full.columns.iter().map(|c| c.name.as_str()).filter(|n| *n == "step" || names.contains(n)).collect();
    assert_eq!(got, want);
    assert_eq!(some.segments, full.segments);
    assert_eq!(some.rows(), 2100);
    for c in &some.columns {
        assert_eq!(Some(c), full.column(&c.name), "column {}", c.name);
    }
    // A column the stream does not have is named in the error.
    let e = savgs_logger::read_columns(tmp.path(), "plant", &["no_such_column"]).unwrap_err().to_string();
    assert!(e.contains("no column `no_such_column`"), "{e}");
}

#[test]
fn a_sample_type_is_still_refused_on_another_stream_after_its_columns_were_accepted() {
    let tmp = TempDir::new("types");
    let mut log = Log::open(tmp.path(), config(100, None, 1)).unwrap();
    let plant_id = log.add::<PlantSample>("plant").unwrap();
    let synthetic_id = log.add_stream("synthetic", &SYNTHETIC_COLUMNS).unwrap();
    log.append(plant_id, &plant(0)).unwrap();
    log.append(plant_id, &plant(1)).unwrap();
    assert!(log.append(synthetic_id, &plant(2)).is_err(), "a PlantSample went into a stream of other columns");
    log.append(synthetic_id, &synthetic(0)).unwrap();
    assert!(log.append(plant_id, &synthetic(1)).is_err(), "a synthetic row went into the plant stream");
}
