//! Missing steps are recorded as gaps, never silently: expected = recorded + missing.

use savgs_logger::{read_stream, Appended, Gap, Log, Manifest, StreamManifest};

use crate::common::{config, synthetic, TempDir, SYNTHETIC_COLUMNS};

fn check_invariant(s: &StreamManifest) {
    assert_eq!(s.recorded + s.missing, s.expected, "stream {}: {s:?}", s.name);
    assert_eq!(s.missing, s.gaps.iter().map(Gap::steps).sum::<u64>());
}

#[test]
fn holes_duplicates_and_the_end_of_a_declared_run() {
    let tmp = TempDir::new("gaps");
    let mut log = Log::open(tmp.path(), config(64, Some(400), 1)).unwrap();
    let id = log.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    for step in 0..100 {
        log.append(id, &synthetic(step)).unwrap();
    }
    log.note_gap_reason(id, "sender restarted (incarnation 1 -> 2)").unwrap();
    // A reason noted again (a repeated receive error) is kept once.
    log.note_gap_reason(id, "sender restarted (incarnation 1 -> 2)").unwrap();
    for step in 150..=201 {
        log.append(id, &synthetic(step)).unwrap();
    }
    // A duplicate and an older step are dropped and counted, not written.
    assert_eq!(log.append(id, &synthetic(201)).unwrap(), Appended::Dropped);
    assert_eq!(log.append(id, &synthetic(7)).unwrap(), Appended::Dropped);
    for step in 205..=300 {
        log.append(id, &synthetic(step)).unwrap();
    }
    let m = log.finish().unwrap();
    let s = m.stream("s").unwrap();
    assert_eq!(
        s.gaps,
        vec![
            Gap { start: 100, end: 149, reason: Some("sender restarted (incarnation 1 -> 2)".into()) },
            Gap { start: 202, end: 204, reason: None },
            Gap { start: 301, end: 399, reason: None },
        ]
    );
    assert_eq!(s.expected, 400);
    assert_eq!(s.recorded, 100 + 52 + 96);
    assert_eq!(s.dropped, 2);
    check_invariant(s);

    // The reason was consumed by the gap it explained; the file agrees with the result.
    let disk = Manifest::read(tmp.path()).unwrap();
    assert_eq!(disk.stream("s").unwrap().gaps, s.gaps);
    let t = read_stream(tmp.path(), "s").unwrap();
    assert_eq!(t.rows() as u64, s.recorded);
    assert!(t.steps().windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn a_late_first_step_is_a_gap_only_when_the_step_count_is_declared() {
    let tmp = TempDir::new("lead");
    let mut declared = Log::open(&tmp.path().join("a"), config(50, Some(100), 1)).unwrap();
    let mut open_ended = Log::open(&tmp.path().join("b"), config(50, None, 1)).unwrap();
    let a = declared.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    let b = open_ended.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    for step in 10..90 {
        declared.append(a, &synthetic(step)).unwrap();
        open_ended.append(b, &synthetic(step)).unwrap();
    }
    let ma = declared.finish().unwrap();
    let mb = open_ended.finish().unwrap();
    let sa = ma.stream("s").unwrap();
    let sb = mb.stream("s").unwrap();
    assert_eq!(sa.gaps.iter().map(|g| (g.start, g.end)).collect::<Vec<_>>(), vec![(0, 9), (90, 99)]);
    assert_eq!(sa.expected, 100);
    assert!(sb.gaps.is_empty());
    assert_eq!(sb.expected, 80);
    check_invariant(sa);
    check_invariant(sb);
}

#[test]
fn a_stream_that_never_sent_is_one_gap_over_the_declared_run() {
    let tmp = TempDir::new("silent");
    let mut log = Log::open(tmp.path(), config(50, Some(30), 1)).unwrap();
    log.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    let m = log.finish().unwrap();
    let s = m.stream("s").unwrap();
    assert_eq!(s.gaps, vec![Gap { start: 0, end: 29, reason: None }]);
    assert_eq!((s.recorded, s.expected), (0, 30));
    check_invariant(s);
}

#[test]
fn the_manifest_of_a_running_log_covers_its_closed_segments() {
    let tmp = TempDir::new("running");
    let mut log = Log::open(tmp.path(), config(100, Some(1000), 1)).unwrap();
    let id = log.add_stream("s", &SYNTHETIC_COLUMNS).unwrap();
    for step in (0..150).chain(160..260) {
        log.append(id, &synthetic(step)).unwrap();
    }
    // Closed: 0..=99 and 100..=149,160..=209; open: 210..=259.
    let m = Manifest::read(tmp.path()).unwrap();
    let s = m.stream("s").unwrap();
    assert!(!m.finished);
    assert_eq!(s.segments.len(), 2);
    assert_eq!(s.last_step, Some(209));
    assert_eq!(s.expected, 210);
    assert_eq!(s.gaps, vec![Gap { start: 150, end: 159, reason: None }]);
    check_invariant(s);
    drop(log);
}
