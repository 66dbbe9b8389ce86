//! Bad input is an error that names the stream, never a panic, and the
//! stream stays usable.

use savgs_ipc_types::{Column, ColumnType, Value};
use savgs_logger::{read_stream, Log, WriteError};

use crate::common::{config, synthetic, TempDir, SYNTHETIC_COLUMNS};

static NO_STEP: [Column; 1] = [Column { name: "x", ty: ColumnType::F64, deterministic: true }];

#[test]
fn bad_rows_are_refused_and_the_stream_goes_on() {
    let tmp = TempDir::new("errors");
    let mut log = Log::open(tmp.path(), config(10, Some(20), 1)).unwrap();
    let id = log.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    for step in 0..5 {
        log.append(id, &synthetic(step)).unwrap();
    }
    let short = [Value::U64(5)];
    let err = log.append_values(id, &short).unwrap_err();
    assert!(matches!(err, WriteError::RowLength { expected: 9, got: 1, .. }), "{err}");
    assert!(err.to_string().contains("stream `s`"));
    let mut wrong = Vec::new();
    savgs_ipc_types::Columns::values(&synthetic(5), &mut wrong);
    wrong[6] = Value::F64(1.0);
    let err = log.append_values(id, &wrong).unwrap_err();
    assert!(matches!(err, WriteError::ValueType { column: "code", .. }), "{err}");
    for step in 5..20 {
        log.append(id, &synthetic(step)).unwrap();
    }
    let m = log.finish().unwrap();
    assert!(m.stream("s").unwrap().gaps.is_empty());
    assert_eq!(read_stream(tmp.path(), "s").unwrap().rows(), 20);
}

#[test]
fn streams_need_a_step_column_a_safe_name_and_one_registration() {
    let tmp = TempDir::new("errors-setup");
    let mut log = Log::open(tmp.path(), config(10, None, 1)).unwrap();
    assert!(matches!(log.add_stream("x", &NO_STEP), Err(WriteError::NoStepColumn { .. })));
    assert!(matches!(log.add_stream("../up", &SYNTHETIC_COLUMNS), Err(WriteError::InvalidName { .. })));
    log.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    assert!(matches!(log.add_stream("s", &SYNTHETIC_COLUMNS), Err(WriteError::DuplicateStream { .. })));
    let err = log.append(log.stream_id("s").unwrap(), &crate::common::plant(0)).unwrap_err();
    assert!(matches!(err, WriteError::SampleType { .. }), "{err}");
}

#[test]
fn a_truncated_segment_is_a_read_error_naming_the_file() {
    let tmp = TempDir::new("truncated");
    let mut log = Log::open(tmp.path(), config(10, Some(20), 1)).unwrap();
    let id = log.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    for step in 0..20 {
        log.append(id, &synthetic(step)).unwrap();
    }
    log.finish().unwrap();
    let f = tmp.path().join("s/s-00001.parquet");
    let bytes = std::fs::read(&f).unwrap();
    std::fs::write(&f, &bytes[..bytes.len() / 2]).unwrap();
    let err = read_stream(tmp.path(), "s").unwrap_err();
    assert!(err.to_string().contains("s-00001.parquet"), "{err}");
}
