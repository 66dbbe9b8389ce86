//! A logger killed mid-segment leaves every closed segment readable; a
//! restarted one resumes in a new segment and records the lost span exactly.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use savgs_logger::{read_stream, Gap, Log, Manifest, WriteError};

use crate::common::{config, files, synthetic, TempDir, SYNTHETIC_COLUMNS};

/// Writes steps `steps` to stream `s` of the log in `dir` and drops the log
/// without finishing it, as a killed process would.
fn write_and_abandon(dir: &Path, incarnation: u32, steps: impl Iterator<Item = u64>) {
    let mut log = Log::open(dir, config(1000, Some(6000), incarnation)).unwrap();
    let id = log.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    for step in steps {
        log.append(id, &synthetic(step)).unwrap();
    }
}

#[test]
fn dropped_writer_then_restart_records_the_lost_span() {
    let tmp = TempDir::new("restart");
    // Incarnation 1 persists 0..=1999; 2000..=2499 are in its open segment.
    write_and_abandon(tmp.path(), 1, 0..2500);
    // The stream's directory holds only complete segments; the open one is
    // in the log's staging directory.
    assert_eq!(files(&tmp.path().join("s")), vec!["s-00000.parquet", "s-00001.parquet"]);
    assert_eq!(files(&tmp.path().join(".partial")), vec!["s-00002.parquet.partial"]);
    let t = read_stream(tmp.path(), "s").unwrap();
    assert_eq!(t.steps(), (0..2000).collect::<Vec<u64>>().as_slice());
    let m = Manifest::read(tmp.path()).unwrap();
    let s = m.stream("s").unwrap();
    assert!(!m.finished);
    assert_eq!((s.recorded, s.expected, s.missing), (2000, 2000, 0));

    // Incarnation 2 comes back while the run is at step 3000.
    let mut log = Log::open(tmp.path(), config(1000, Some(6000), 2)).unwrap();
    let id = log.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    assert_eq!(log.stream(id).unwrap().last_step(), Some(1999));
    for step in 3000..6000 {
        log.append(id, &synthetic(step)).unwrap();
    }
    let m = log.finish().unwrap();
    let s = m.stream("s").unwrap();
    assert_eq!(s.gaps.len(), 1, "{:?}", s.gaps);
    assert_eq!((s.gaps[0].start, s.gaps[0].end), (2000, 2999));
    let reason = s.gaps[0].reason.as_deref().unwrap();
    assert!(reason.contains("logger restarted (incarnation 2)") && reason.contains("after 1999"), "{reason}");
    assert_eq!((s.recorded, s.expected, s.missing), (5000, 6000, 1000));
    assert_eq!(s.abandoned, vec![".partial/s-00002.parquet.partial"]);
    assert_eq!(m.incarnations, vec![1, 2]);
    // The new incarnation starts a new segment index, past the abandoned one.
    assert_eq!(s.segments.iter().map(|g| g.index).collect::<Vec<_>>(), vec![0, 1, 3, 4, 5]);
    assert_eq!(s.segments.iter().map(|g| g.incarnation).collect::<Vec<_>>(), vec![1, 1, 2, 2, 2]);

    let t = read_stream(tmp.path(), "s").unwrap();
    let want: Vec<u64> = (0..2000).chain(3000..6000).collect();
    assert_eq!(t.steps(), want.as_slice());
    let x0 = t.f64("x0").unwrap();
    for (i, step) in want.iter().enumerate() {
        assert_eq!(x0[i].to_bits(), synthetic(*step).x[0].to_bits());
    }
}

#[test]
fn restart_replaying_persisted_steps_drops_them_and_loses_nothing() {
    let tmp = TempDir::new("replay");
    write_and_abandon(tmp.path(), 1, 0..1000);
    let mut log = Log::open(tmp.path(), config(1000, Some(1500), 2)).unwrap();
    let id = log.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    // A publisher's history hands the new subscriber steps it already has.
    for step in 990..1500 {
        log.append(id, &synthetic(step)).unwrap();
    }
    let m = log.finish().unwrap();
    let s = m.stream("s").unwrap();
    assert!(s.gaps.is_empty(), "{:?}", s.gaps);
    assert_eq!((s.recorded, s.expected, s.dropped), (1500, 1500, 10));
}

#[test]
fn restart_of_a_stream_with_nothing_persisted_records_it_from_step_0() {
    let tmp = TempDir::new("restart-empty");
    write_and_abandon(tmp.path(), 1, 0..300);
    // The partial file alone marks the directory as written before.
    let mut log = Log::open(tmp.path(), config(1000, Some(6000), 2)).unwrap();
    let id = log.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    for step in 400..6000 {
        log.append(id, &synthetic(step)).unwrap();
    }
    let m = log.finish().unwrap();
    let s = m.stream("s").unwrap();
    assert_eq!(s.gaps.len(), 1);
    assert_eq!((s.gaps[0].start, s.gaps[0].end), (0, 399));
    assert!(s.gaps[0].reason.as_deref().unwrap().contains("no step of this stream was persisted"));
    assert_eq!(s.recorded + s.missing, s.expected);
}

#[test]
fn a_restart_must_have_a_newer_incarnation_and_the_same_run() {
    let tmp = TempDir::new("stale");
    write_and_abandon(tmp.path(), 3, 0..1000);
    let mut log = Log::open(tmp.path(), config(1000, Some(6000), 3)).unwrap();
    let err = log.add_stream("s", &SYNTHETIC_COLUMNS).expect_err("same incarnation must be refused");
    assert!(matches!(err, WriteError::StaleIncarnation { found: 3, incarnation: 3, .. }), "{err}");
    drop(log);
    let mut other = config(1000, Some(6000), 4);
    other.run_id = "another-run".into();
    let mut log = Log::open(tmp.path(), other).unwrap();
    let err = log.add_stream("s", &SYNTHETIC_COLUMNS).expect_err("another run must be refused");
    assert!(matches!(err, WriteError::OtherRun { .. }), "{err}");
}

#[test]
fn a_live_log_locks_its_directory() {
    let tmp = TempDir::new("lock");
    let first = Log::open(tmp.path(), config(100, None, 1)).unwrap();
    let err = Log::open(tmp.path(), config(100, None, 2)).err().expect("a second writer must be refused");
    assert!(matches!(err, WriteError::Locked { .. }), "{err}");
    drop(first);
    Log::open(tmp.path(), config(100, None, 2)).unwrap();
}

const CHILD_DIR_VAR: &str = "SAVGS_LOGGER_TEST_KILL_DIR";

/// Run by `killed_process_leaves_closed_segments_readable` in a child
/// process, which it SIGKILLs mid-run; ignored when run on its own.
#[test]
#[ignore = "helper: run as a child process by killed_process_leaves_closed_segments_readable"]
fn kill_child_writer() {
    let Ok(dir) = std::env::var(CHILD_DIR_VAR) else { return };
    let mut log = Log::open(Path::new(&dir), config(500, Some(u64::MAX / 2), 1)).unwrap();
    let id = log.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    for step in 0.. {
        log.append(id, &synthetic(step)).unwrap();
        if step % 100 == 0 {
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

#[test]
fn killed_process_leaves_closed_segments_readable() {
    let tmp = TempDir::new("sigkill");
    let exe = std::env::current_exe().unwrap();
    let mut child = Command::new(exe)
        .args(["--exact", "kill_restart::kill_child_writer", "--ignored", "--nocapture", "--test-threads=1"])
        .env(CHILD_DIR_VAR, tmp.path())
        .spawn()
        .unwrap();
    // Wait (with a generous watchdog, not a speed assertion) until a few
    // segments are closed, then kill the child wherever it is.
    let watchdog = Instant::now() + Duration::from_secs(120);
    loop {
        let closed = files(&tmp.path().join("s")).iter().filter(|n| n.ends_with(".parquet")).count();
        if closed >= 3 {
            break;
        }
        if Instant::now() > watchdog || child.try_wait().unwrap().is_some() {
            let _ = child.kill();
            panic!("the child closed {closed} segments before the watchdog or its exit");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();

    let t = read_stream(tmp.path(), "s").unwrap();
    assert!(t.rows() >= 1500 && t.rows().is_multiple_of(500), "{} rows", t.rows());
    let steps = t.steps();
    assert_eq!(steps, (0..t.rows() as u64).collect::<Vec<u64>>().as_slice());
    // The manifest is never half written: it parses, and it covers a prefix
    // of the closed segments (it is rewritten after each close).
    let m = Manifest::read(tmp.path()).unwrap();
    let s = m.stream("s").unwrap();
    assert!(s.recorded <= t.rows() as u64 && s.recorded >= 1000, "{s:?}");
    assert_eq!(s.recorded, s.expected);

    let last = *steps.last().unwrap();
    let resume = last + 1000;
    let mut log = Log::open(tmp.path(), config(500, Some(resume + 500), 2)).unwrap();
    let id = log.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    for step in resume..resume + 500 {
        log.append(id, &synthetic(step)).unwrap();
    }
    let m = log.finish().unwrap();
    let s = m.stream("s").unwrap();
    assert_eq!(s.gaps.len(), 1);
    let g: &Gap = &s.gaps[0];
    assert_eq!((g.start, g.end), (last + 1, resume - 1));
    assert_eq!(s.recorded, t.rows() as u64 + 500);
    assert_eq!(s.recorded + s.missing, s.expected);
}
