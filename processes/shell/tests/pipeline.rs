//! Lock-step and real-time runs of the real process binaries
//! (target/release/savgs-plant, -drive, -supervisor; build them first with
//! `cargo build --release`). Each test has its own run id, a timeout on
//! every wait, children killed on drop, and checks afterwards that nothing
//! of the run is left in /dev/shm or /tmp/iceoryx2.

use savgs_config::Corner;
use savgs_ipc_types::{
    DriveSample, PlantSample, ProcessState, ReferenceSample, SenderId, LINK_TORQUE, LINK_UNPOWERED,
};
use savgs_shell::control::RunControlError;
use savgs_shell::bus::{Bus, Rx, MAX_BUFFER};
use savgs_shell::control::describe;
use savgs_shell::launch::RunResources;
use savgs_shell::protocol::{NullDrive, NullSupervisor};
use savgs_shell::{cleanup_run, ChildProcess, Launcher, RunControl, RunId};
use std::path::PathBuf;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

const ALL: [SenderId; 6] =
    [SenderId::Plant, SenderId::DriveFL, SenderId::DriveFR, SenderId::DriveRL, SenderId::DriveRR, SenderId::Supervisor];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn unique_run(name: &str) -> RunId {
    let ns = SystemTime::now().duration_since(UNIX_EPOCH).unwrap().subsec_nanos();
    RunId::new(&format!("t-{name}-{}-{ns}", std::process::id())).unwrap()
}

fn common(run: &RunId, mode: &str, steps: u64, null: bool) -> Vec<String> {
    let mut a: Vec<String> = vec![
        "--run-id".into(),
        run.to_string(),
        "--preset".into(),
        root().join(savgs_config::DEFAULT_PRESET_DIR).display().to_string(),
        "--maneuver".into(),
        root().join("config/maneuvers/m1.toml").display().to_string(),
        "--mode".into(),
        mode.into(),
        "--steps".into(),
        steps.to_string(),
    ];
    if null {
        a.push("--null-model".into());
    }
    a
}

/// What the test process sees of a run, as a logger would.
struct Observer {
    _bus: Bus,
    plant: Rx<PlantSample>,
    drives: Vec<Rx<DriveSample>>,
    refs: Rx<ReferenceSample>,
}

impl Observer {
    fn open(run: &RunId) -> Observer {
        let bus = Bus::open(run, "test-observer").unwrap();
        let plant = bus.subscriber(&bus.plant_state().unwrap(), MAX_BUFFER, "plant").unwrap();
        let drives = Corner::ALL
            .iter()
            .map(|c| bus.subscriber(&bus.drive_state(*c).unwrap(), MAX_BUFFER, "drive").unwrap())
            .collect();
        let refs = bus.subscriber(&bus.reference().unwrap(), MAX_BUFFER, "ref").unwrap();
        Observer { _bus: bus, plant, drives, refs }
    }

    /// Takes what arrived (a subscriber cannot read the samples of a
    /// publisher that is gone, so this runs while the processes do).
    fn take(&self, seen: &mut Seen) {
        self.plant.drain(|s| seen.plant.push(s)).unwrap();
        for (rx, v) in self.drives.iter().zip(seen.drives.iter_mut()) {
            rx.drain(|s| v.push(s)).unwrap();
        }
        self.refs.drain(|s| seen.refs.push(s)).unwrap();
    }
}

#[derive(Default)]
struct Seen {
    plant: Vec<PlantSample>,
    drives: [Vec<DriveSample>; 4],
    refs: Vec<ReferenceSample>,
}

struct Run {
    id: RunId,
    ctl: Option<RunControl>,
    obs: Option<Observer>,
    children: Vec<ChildProcess>,
    launcher: Launcher,
    seen: Seen,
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
    fn new(name: &str) -> Run {
        let id = unique_run(name);
        let ctl = Some(RunControl::open(&id).unwrap());
        let obs = Some(Observer::open(&id));
        Run { id, ctl, obs, children: Vec::new(), launcher: Launcher::new().unwrap(), seen: Seen::default() }
    }

    fn ctl(&mut self) -> &mut RunControl {
        self.ctl.as_mut().unwrap()
    }

    /// Waits until every process in `who` reported Finished, taking samples
    /// meanwhile; then tells every process to stop.
    fn wait_finished(&mut self, who: &[SenderId], timeout: Duration) {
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

    fn spawn_all(&mut self, mode: &str, steps: u64, null: bool) {
        let c = common(&self.id, mode, steps, null);
        self.children.push(self.launcher.spawn("savgs-plant", &c).unwrap());
        for corner in ["FL", "FR", "RL", "RR"] {
            let mut a = vec!["--corner".to_string(), corner.to_string()];
            a.extend(c.iter().cloned());
            self.children.push(self.launcher.spawn("savgs-drive", &a).unwrap());
        }
        self.children.push(self.launcher.spawn("savgs-supervisor", &c).unwrap());
    }

    fn wait_exit_ok(&mut self) {
        for ch in &mut self.children {
            let st = ch.wait_timeout(Duration::from_secs(30)).unwrap();
            assert!(st.is_some_and(|s| s.success()), "{} exit: {st:?}", ch.name());
        }
    }

    /// Ends the run: our own nodes go, then the run's resources, and checks
    /// nothing of it is left.
    fn finish(mut self, resources: RunResources) {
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

fn check_null_exchange(steps: u64, seen: &Seen) {
    let (plant, drives, refs) = (&seen.plant, &seen.drives, &seen.refs);
    let steps_seen: Vec<u64> = plant.iter().map(|s| s.header.step).collect();
    assert_eq!(steps_seen, (0..=steps).collect::<Vec<_>>(), "every plant sample once, in order");
    for (c, ds) in drives.iter().enumerate() {
        let seen: Vec<u64> = ds.iter().map(|s| s.header.step).collect();
        assert_eq!(seen, (0..=steps).collect::<Vec<_>>(), "drive {c}: one answer per step");
        for s in ds {
            assert_eq!(s.corner as usize, c);
            assert_eq!(s.header.incarnation, 1);
            let k = s.header.step;
            // Delay d = 1 (sim.toml): step k uses the reference of k-1, 0 at k = 0.
            let expected = if k == 0 { 0.0 } else { NullSupervisor::reference(k - 1, c) };
            assert_eq!(s.reference_valid, 1, "drive {c} step {k}");
            assert_eq!(s.reference_in_rad, expected, "drive {c} step {k}");
        }
    }
    let ref_steps: Vec<u64> = refs.iter().map(|s| s.header.step).collect();
    assert_eq!(ref_steps, (0..=steps).collect::<Vec<_>>());
    for s in &plant[1..] {
        let k = s.header.step;
        for c in 0..4 {
            assert_eq!(s.link_drive[c], LINK_TORQUE);
            assert_eq!(s.drive_incarnation[c], 1);
            // The torque applied over period k-1 -> k is the drive's answer to step k-1.
            assert_eq!(s.link_torque_nm[c], NullDrive::torque(k - 1, c), "corner {c} step {k}");
        }
    }
}

#[test]
fn lockstep_null_model_exchanges_every_step_and_leaves_nothing() {
    let steps = 400;
    let mut run = Run::new("ls-null");
    run.spawn_all("lockstep", steps, true);
    run.ctl().wait_ready(&ALL, Duration::from_secs(30)).unwrap();
    let resources = RunResources::snapshot(&run.id).unwrap();
    assert!(resources.services.len() >= 10, "{resources:?}");
    run.ctl().start().unwrap();
    run.wait_finished(&ALL, Duration::from_secs(60));
    run.wait_exit_ok();
    check_null_exchange(steps, &run.seen);
    let ps = *run.ctl().latest(SenderId::Plant).unwrap();
    assert_eq!(ps.state, ProcessState::Finished as u32, "{}", describe(&ps));
    assert_eq!(ps.last_step, steps, "{}", describe(&ps));
    assert_eq!(ps.lost_drive_samples, [0; 4], "{}", describe(&ps));
    assert_eq!(ps.lost_reference_samples, 0, "{}", describe(&ps));
    run.finish(resources);
}
