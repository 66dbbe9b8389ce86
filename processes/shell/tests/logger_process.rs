//! The `savgs-logger` process against a test publisher on real iceoryx2
//! services: readiness, recording, the three ways it stops (expected steps
//! reached, Stop command, SIGTERM), and a SIGKILL + restart whose lost span
//! is recorded exactly. Every test has a watchdog and removes its files and
//! the run's iceoryx2 resources, also when it fails.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use savgs_config::Corner;
use savgs_ipc_types::{DriveSample, Header, PlantSample, ReferenceSample, SenderId};
use savgs_logger::{read_stream, Manifest};
use savgs_shell::bus::{event_id, Bus, Tx, Wake};
use savgs_shell::{cleanup_run, RunControl, RunId};

const WATCHDOG: Duration = Duration::from_secs(60);

/// A run: unique id, temp dir, the logger child; cleans up on drop.
struct Run {
    id: RunId,
    dir: PathBuf,
    child: Option<Child>,
}

impl Run {
    fn new(tag: &str) -> Run {
        static N: AtomicU32 = AtomicU32::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let id = RunId::new(&format!("logtest-{tag}-{}-{n}", std::process::id())).unwrap();
        let dir = std::env::temp_dir().join(format!("savgs-logger-proc-{id}"));
        let _ = std::fs::remove_dir_all(&dir);
        Run { id, dir, child: None }
    }

    fn log_dir(&self) -> PathBuf {
        self.dir.join("log")
    }

    fn spawn(&mut self, case: &str, expected: Option<u64>, incarnation: u32) {
        let preset = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/presets/sports-car");
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_savgs-logger"));
        cmd.args(["--run-id", self.id.as_str(), "--case", case, "--incarnation", &incarnation.to_string()])
            .arg("--out")
            .arg(self.log_dir())
            .arg("--preset")
            .arg(preset);
        if let Some(n) = expected {
            cmd.args(["--expected-steps", &n.to_string()]);
        }
        self.child = Some(cmd.spawn().expect("spawn savgs-logger"));
    }

    fn wait_exit(&mut self) -> ExitStatus {
        let child = self.child.as_mut().expect("a logger child");
        let t0 = Instant::now();
        loop {
            if let Some(st) = child.try_wait().unwrap() {
                self.child = None;
                return st;
            }
            assert!(t0.elapsed() < WATCHDOG, "the logger did not exit within the watchdog");
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    fn signal(&self, sig: &str) {
        let pid = self.child.as_ref().expect("a logger child").id();
        let st = Command::new("kill").args([sig, &pid.to_string()]).status().unwrap();
        assert!(st.success());
    }
}

impl Drop for Run {
    fn drop(&mut self) {
        if let Some(c) = self.child.as_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
        let _ = cleanup_run(&self.id);
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The plant, drives and supervisor, as far as the logger can tell.
struct Publisher {
    _bus: Bus,
    plant: Tx<PlantSample>,
    drives: Vec<Tx<DriveSample>>,
    reference: Tx<ReferenceSample>,
    wake: Wake,
}

impl Publisher {
    fn open(run: &RunId) -> Publisher {
        let bus = Bus::open(run, "test-publisher").unwrap();
        let plant = bus.publisher(&bus.plant_state().unwrap(), "plant/state").unwrap();
        let drives = Corner::ALL.iter().map(|c| bus.publisher(&bus.drive_state(*c).unwrap(), "drive/state").unwrap()).collect();
        let reference = bus.publisher(&bus.reference().unwrap(), "supervisor/reference").unwrap();
        let wake = bus.notifier(&bus.wake().unwrap(), "plant/wake").unwrap();
        Publisher { _bus: bus, plant, drives, reference, wake }
    }

    /// Publishes steps `steps` of every stream; `drive_fl` gives the
    /// incarnation of drive FL's sample of a step, or None to skip it. Paced
    /// in chunks far below what the logger's buffers hold.
    fn publish(&self, steps: std::ops::Range<u64>, drive_fl: impl Fn(u64) -> Option<u32>) {
        for k in steps {
            self.plant.send(&plant(k)).unwrap();
            for (c, tx) in self.drives.iter().enumerate() {
                let inc = if c == 0 { drive_fl(k) } else { Some(1) };
                if let Some(inc) = inc {
                    tx.send(&drive(c, k, inc)).unwrap();
                }
            }
            self.reference.send(&reference(k)).unwrap();
            self.wake.notify(event_id::SAMPLE).unwrap();
            if k % 50 == 49 {
                std::thread::sleep(Duration::from_millis(25));
            }
        }
    }
}

fn plant(k: u64) -> PlantSample {
    let mut s = PlantSample { header: Header::new(SenderId::Plant, 1, k, k as f64 * 1e-3), ..Default::default() };
    s.chassis.pitch_rad = (k as f64 * 0.003).sin() * 0.02;
    s.link_angle_rad = [k as f64 * 1e-5, -(k as f64) * 1e-5, 0.1, f64::from_bits(0x8000_0000_0000_0001)];
    s
}

fn drive(c: usize, k: u64, incarnation: u32) -> DriveSample {
    let sender = SenderId::drive(c).unwrap();
    let mut s = DriveSample { header: Header::new(sender, incarnation, k, k as f64 * 1e-3), ..Default::default() };
    s.corner = c as u32;
    s.period.link_torque_nm = (k as f64 * 0.01 + c as f64).cos() * 40.0;
    s
}

fn reference(k: u64) -> ReferenceSample {
    let mut s = ReferenceSample { header: Header::new(SenderId::Supervisor, 1, k, k as f64 * 1e-3), ..Default::default() };
    s.reference_rad = [0.01 * k as f64; 4];
    s
}

fn wait_ready(ctl: &mut RunControl) {
    ctl.wait_ready(&[SenderId::Logger], WATCHDOG).expect("logger ready");
}

#[test]
fn records_every_stream_and_finishes_at_the_expected_step() {
    let mut run = Run::new("complete");
    let mut ctl = RunControl::open(&run.id).unwrap();
    let publisher = Publisher::open(&run.id);
    run.spawn("savgs", Some(2000), 1);
    wait_ready(&mut ctl);
    // Drive FL "dies" for steps 800..=1099 and comes back as incarnation 2.
    publisher.publish(0..2000, |k| match k {
        0..800 => Some(1),
        800..1100 => None,
        _ => Some(2),
    });
    let st = run.wait_exit();
    assert!(st.success(), "logger exit: {st}");

    let m = Manifest::read(&run.log_dir()).unwrap();
    assert!(m.finished);
    assert_eq!(m.segment_rows, 2000);
    let names: Vec<&str> = m.streams.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["drive-FL", "drive-FR", "drive-RL", "drive-RR", "plant", "supervisor"]);
    for s in &m.streams {
        assert_eq!(s.expected, 2000, "{}", s.name);
        if s.name == "drive-FL" {
            assert_eq!(s.gaps.len(), 1, "{:?}", s.gaps);
            assert_eq!((s.gaps[0].start, s.gaps[0].end), (800, 1099));
            assert_eq!(s.gaps[0].reason.as_deref(), Some("sender restarted (incarnation 1 -> 2)"));
            assert_eq!(s.recorded, 1700);
        } else {
            assert!(s.gaps.is_empty(), "{}: {:?}", s.name, s.gaps);
            assert_eq!(s.recorded, 2000, "{}", s.name);
        }
    }
    let t = read_stream(&run.log_dir(), "plant").unwrap();
    let pitch = t.f64("pitch_rad").unwrap();
    let angle_rr = t.f64("link_angle_rr_rad").unwrap();
    for k in 0..2000u64 {
        assert_eq!(pitch[k as usize].to_bits(), plant(k).chassis.pitch_rad.to_bits());
        assert_eq!(angle_rr[k as usize].to_bits(), 0x8000_0000_0000_0001);
    }
    let d = read_stream(&run.log_dir(), "drive-RL").unwrap();
    let torque = d.f64("link_torque_nm").unwrap();
    assert_eq!(torque[1234].to_bits(), drive(2, 1234, 1).period.link_torque_nm.to_bits());
}

#[test]
fn a_stream_that_ends_early_does_not_keep_the_logger_running() {
    let mut run = Run::new("grace");
    let mut ctl = RunControl::open(&run.id).unwrap();
    let publisher = Publisher::open(&run.id);
    run.spawn("savgs", Some(500), 1);
    wait_ready(&mut ctl);
    // Drive FL dies at step 300 and is not restarted: the logger finishes a
    // grace period after the plant's last step, with the tail as a gap.
    publisher.publish(0..500, |k| (k < 300).then_some(1));
    let st = run.wait_exit();
    assert!(st.success(), "logger exit: {st}");
    let m = Manifest::read(&run.log_dir()).unwrap();
    assert!(m.finished);
    let s = m.stream("drive-FL").unwrap();
    assert_eq!(s.gaps.len(), 1, "{:?}", s.gaps);
    assert_eq!((s.gaps[0].start, s.gaps[0].end, s.recorded, s.expected), (300, 499, 300, 500));
    assert_eq!(m.stream("drive-FR").unwrap().recorded, 500);
}

#[test]
fn passive_case_records_only_the_plant_and_stops_on_command() {
    let mut run = Run::new("stop");
    let mut ctl = RunControl::open(&run.id).unwrap();
    let publisher = Publisher::open(&run.id);
    run.spawn("passive", Some(1000), 1);
    wait_ready(&mut ctl);
    publisher.publish(0..600, |_| Some(1));
    // Give the last samples a moment to be drained; Stop drains once more anyway.
    std::thread::sleep(Duration::from_millis(100));
    ctl.stop().unwrap();
    let st = run.wait_exit();
    assert!(st.success(), "logger exit: {st}");
    let m = Manifest::read(&run.log_dir()).unwrap();
    assert_eq!(m.streams.len(), 1);
    let s = m.stream("plant").unwrap();
    // Stopped before the declared end: the rest is a gap, never silence.
    assert_eq!((s.recorded, s.expected, s.missing), (600, 1000, 400));
    assert_eq!((s.gaps[0].start, s.gaps[0].end), (600, 999));
    assert!(!run.log_dir().join("drive-FL").exists());
}

#[test]
fn sigterm_flushes_and_sigkill_then_restart_records_the_lost_span() {
    let mut run = Run::new("restart");
    let mut ctl = RunControl::open(&run.id).unwrap();
    let publisher = Publisher::open(&run.id);
    run.spawn("savgs", Some(9000), 1);
    wait_ready(&mut ctl);
    // segment_rows is 2000: steps 0..=3999 are in closed segments, the rest
    // of incarnation 1 is in its open segment when it is killed.
    publisher.publish(0..4500, |_| Some(1));
    let t0 = Instant::now();
    while read_stream(&run.log_dir(), "supervisor").map(|t| t.rows()).unwrap_or(0) < 4000 {
        assert!(t0.elapsed() < WATCHDOG, "segments 0 and 1 never closed");
        std::thread::sleep(Duration::from_millis(20));
    }
    run.signal("-KILL");
    let st = run.wait_exit();
    assert!(!st.success());
    // Steps 4500..=5999 happen while no logger runs.
    publisher.publish(4500..6000, |_| Some(1));

    let mut ctl2 = RunControl::open(&run.id).unwrap();
    run.spawn("savgs", Some(9000), 2);
    wait_ready(&mut ctl2);
    publisher.publish(6000..7000, |_| Some(1));
    std::thread::sleep(Duration::from_millis(200));
    run.signal("-TERM");
    let st = run.wait_exit();
    assert!(st.success(), "SIGTERM exit: {st}");

    let m = Manifest::read(&run.log_dir()).unwrap();
    assert!(m.finished);
    assert_eq!(m.incarnations, vec![1, 2]);
    for s in &m.streams {
        // The plant stream's history (16 samples) reaches the new subscriber,
        // the drives' 4, the supervisor's 128: the restart gap ends where
        // what the new logger got begins, and that is exactly what is missing.
        let t = read_stream(&run.log_dir(), &s.name).unwrap();
        let steps = t.steps();
        assert_eq!(steps.len() as u64, s.recorded);
        assert_eq!(steps[3999], 3999, "{}", s.name);
        let resumed_at = steps[4000];
        assert!(resumed_at > 4000 && resumed_at <= 6000, "{}: resumed at {resumed_at}", s.name);
        assert_eq!(steps[4000..], (resumed_at..7000).collect::<Vec<u64>>()[..], "{}", s.name);
        assert_eq!(s.gaps.len(), 2, "{}: {:?}", s.name, s.gaps);
        assert_eq!((s.gaps[0].start, s.gaps[0].end), (4000, resumed_at - 1), "{}", s.name);
        assert!(s.gaps[0].reason.as_deref().unwrap().contains("logger restarted (incarnation 2)"));
        assert_eq!((s.gaps[1].start, s.gaps[1].end), (7000, 8999), "{}", s.name);
        assert_eq!(s.recorded + s.missing, s.expected);
        assert_eq!(s.abandoned.len(), 1, "{}: {:?}", s.name, s.abandoned);
    }
}
