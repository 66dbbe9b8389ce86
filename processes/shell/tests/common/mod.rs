//! Shared by the tests that run the real process binaries
//! (target/release/savgs-plant, -drive, -supervisor; build them first with
//! `cargo build --release`). Each test has its own run id, a timeout on
//! every wait, children killed on drop (also when an assertion fails), and
//! checks afterwards that nothing of the run is left in /dev/shm or
//! /tmp/iceoryx2.
#![allow(dead_code)]

use savgs_config::Corner;
use savgs_ipc_types::{DriveSample, PlantSample, ReferenceSample, SenderId};
use savgs_shell::bus::{Bus, Rx, MAX_BUFFER};
use savgs_shell::control::{describe, RunControlError};
use savgs_shell::launch::RunResources;
use savgs_shell::{cleanup_run, ChildProcess, Launcher, RunControl, RunId};
use std::path::PathBuf;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

pub const ALL: [SenderId; 6] = [SenderId::Plant, SenderId::DriveFL, SenderId::DriveFR, SenderId::DriveRL, SenderId::DriveRR, SenderId::Supervisor];

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn unique_run(name: &str) -> RunId {
    let ns = SystemTime::now().duration_since(UNIX_EPOCH).unwrap().subsec_nanos();
    RunId::new(&format!("t-{name}-{}-{ns}", std::process::id())).unwrap()
}

/// A copy of the shipped preset in a temporary directory, with each
/// `(file, from, to)` edit applied (each `from` must occur); removed on drop.
pub struct PresetCopy(pub std::path::PathBuf);

impl PresetCopy {
    pub fn new(tag: &str, edits: &[(&str, &str, &str)]) -> PresetCopy {
        let dir = std::env::temp_dir().join(format!("savgs-shell-test-preset-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let src = root().join(savgs_config::DEFAULT_PRESET_DIR);
        for f in savgs_config::PRESET_FILES {
            let mut text = std::fs::read_to_string(src.join(f)).unwrap();
            for (file, from, to) in edits.iter().filter(|(file, ..)| *file == f) {
                assert!(text.contains(from), "{file}: no `{from}`");
                text = text.replace(from, to);
            }
            std::fs::write(dir.join(f), text).unwrap();
        }
        PresetCopy(dir)
    }
}

impl Drop for PresetCopy {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

pub fn common(run: &RunId, mode: &str, steps: u64, null: bool) -> Vec<String> {
    common_case(run, mode, "savgs", steps, null)
}

pub fn common_case(run: &RunId, mode: &str, case: &str, steps: u64, null: bool) -> Vec<String> {
    let mut a: Vec<String> = vec![
        "--run-id".into(),
        run.to_string(),
        "--preset".into(),
        root().join(savgs_config::DEFAULT_PRESET_DIR).display().to_string(),
        "--maneuver".into(),
        root().join("config/maneuvers/m1.toml").display().to_string(),
        "--mode".into(),
        mode.into(),
        "--case".into(),
        case.into(),
        "--steps".into(),
        steps.to_string(),
    ];
    if null {
        a.push("--null-model".into());
    }
    a
}

/// What the test process sees of a run, as a logger would.
pub struct Observer {
    _bus: Bus,
    plant: Rx<PlantSample>,
    drives: Vec<Rx<DriveSample>>,
    refs: Rx<ReferenceSample>,
}

impl Observer {
    pub fn open(run: &RunId) -> Observer {
        let bus = Bus::open(run, "test-observer").unwrap();
        let plant = bus.subscriber(&bus.plant_state().unwrap(), MAX_BUFFER, "plant").unwrap();
        let drives = Corner::ALL.iter().map(|c| bus.subscriber(&bus.drive_state(*c).unwrap(), MAX_BUFFER, "drive").unwrap()).collect();
        let refs = bus.subscriber(&bus.reference().unwrap(), MAX_BUFFER, "ref").unwrap();
        Observer { _bus: bus, plant, drives, refs }
    }

    /// Takes what arrived (a subscriber cannot read the samples of a
    /// publisher that is gone, so this runs while the processes do).
    pub fn take(&self, seen: &mut Seen) {
        self.plant.drain(|s| seen.plant.push(s)).unwrap();
        for (rx, v) in self.drives.iter().zip(seen.drives.iter_mut()) {
            rx.drain(|s| v.push(s)).unwrap();
        }
        self.refs.drain(|s| seen.refs.push(s)).unwrap();
    }
}

#[derive(Default)]
pub struct Seen {
    pub plant: Vec<PlantSample>,
    pub drives: [Vec<DriveSample>; 4],
    pub refs: Vec<ReferenceSample>,
}

pub struct Run {
    pub id: RunId,
    pub ctl: Option<RunControl>,
    pub obs: Option<Observer>,
    pub children: Vec<ChildProcess>,
    pub launcher: Launcher,
    pub seen: Seen,
}

impl Drop for Run {
    /// Also on a failed assertion: kill the children, close our nodes, remove
    /// the run's resources.
    fn drop(&mut self) {
        self.children.clear();
        self.obs = None;
        self.ctl = None;
        let _ = cleanup_run(&self.id);
    }
}

impl Run {
    pub fn new(name: &str) -> Run {
        let id = unique_run(name);
        let ctl = Some(RunControl::open(&id).unwrap());
        let obs = Some(Observer::open(&id));
        Run { id, ctl, obs, children: Vec::new(), launcher: Launcher::new().unwrap(), seen: Seen::default() }
    }

    pub fn ctl(&mut self) -> &mut RunControl {
        self.ctl.as_mut().unwrap()
    }

    /// Waits until every process in `who` reported Finished, taking samples
    /// meanwhile; then tells every process to stop.
    pub fn wait_finished(&mut self, who: &[SenderId], timeout: Duration) {
        let t0 = std::time::Instant::now();
        loop {
            self.obs.as_ref().unwrap().take(&mut self.seen);
            let ctl = self.ctl.as_mut().unwrap();
            match ctl.wait_finished(who, Duration::from_millis(20)) {
                Ok(()) => break,
                Err(RunControlError::NotFinished { .. }) if t0.elapsed() < timeout => continue,
                Err(e) => panic!("{e}; {:?}", ctl.statuses().map(describe).collect::<Vec<_>>()),
            }
        }
        self.obs.as_ref().unwrap().take(&mut self.seen);
        self.ctl().stop().unwrap();
    }

    pub fn spawn_all(&mut self, mode: &str, steps: u64, null: bool) {
        let c = common(&self.id, mode, steps, null);
        self.spawn_all_with(&c);
    }

    pub fn spawn_all_with(&mut self, c: &[String]) {
        let c = c.to_vec();
        self.children.push(self.launcher.spawn("savgs-plant", &c).unwrap());
        for corner in ["FL", "FR", "RL", "RR"] {
            self.spawn_drive(corner, 1, &c);
        }
        self.children.push(self.launcher.spawn("savgs-supervisor", &c).unwrap());
    }

    /// Starts a drive; returns its index in `children`.
    pub fn spawn_drive(&mut self, corner: &str, incarnation: u32, common: &[String]) -> usize {
        let mut a = vec!["--corner".to_string(), corner.to_string()];
        a.extend(common.iter().cloned());
        a.extend(["--incarnation".to_string(), incarnation.to_string()]);
        self.children.push(self.launcher.spawn("savgs-drive", &a).unwrap());
        self.children.len() - 1
    }

    pub fn wait_exit_ok(&mut self) {
        for ch in &mut self.children {
            let st = ch.wait_timeout(Duration::from_secs(30)).unwrap();
            assert!(st.is_some_and(|s| s.success()), "{} exit: {st:?}", ch.name());
        }
    }

    /// Ends the run: our own nodes go, then the run's resources, and checks
    /// nothing of it is left.
    pub fn finish(mut self, resources: RunResources) {
        self.children.clear();
        self.obs = None;
        self.ctl = None;
        cleanup_run(&self.id).unwrap();
        let left = resources.leftovers();
        assert!(left.is_empty(), "left behind: {left:?}");
        let mut after = RunResources::snapshot(&self.id).unwrap();
        after.nodes.retain(|n| !n.0.ends_with("/cleanup"));
        assert!(after.services.is_empty() && after.nodes.is_empty(), "{after:?}");
    }
}
