//! Lock-step runs of the real process binaries with `--null-model`
//! (target/release/savgs-plant, -drive, -supervisor; build them first with
//! `cargo build --release`): every step exchanged, the fail-safe, cleanup.

mod common;

use common::*;
use savgs_config::Suspension;
use savgs_ipc_types::PlantSample;
use savgs_ipc_types::{ProcessState, SenderId, LINK_TORQUE, LINK_UNPOWERED};
use savgs_shell::bus::Bus;
use savgs_shell::control::describe;
use savgs_shell::launch::RunResources;
use savgs_shell::protocol::{finish_plant_sample, initial_links, NullDrive, NullSupervisor};
use std::time::Duration;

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
    // The leak check sees the live run's files in both places (so that an
    // empty list after cleanup means something).
    // The run has its own iceoryx2 domain: its /dev/shm files carry its
    // prefix, its directories are under its own root, and nothing is in
    // iceoryx2's default /tmp/iceoryx2.
    let live = resources.leftovers();
    let shm = run.id.shm_prefix();
    let root = run.id.iox_root();
    assert!(live.iter().any(|p| p.starts_with("/dev/shm") && p.file_name().unwrap().to_string_lossy().starts_with(&shm)), "{live:?}");
    assert!(live.iter().any(|p| p.starts_with(root.join("services"))), "{live:?}");
    assert!(live.iter().any(|p| p.starts_with(root.join("nodes"))), "{live:?}");
    assert!(!live.iter().any(|p| p.starts_with("/tmp/iceoryx2")), "{live:?}");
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

/// A drive killed before Start is declared lost at step 0 (after the
/// lock-step deadline); its corner is Unpowered until a restarted drive of
/// incarnation 2 answers, from then on it is driven again. The other corners
/// never notice.
#[test]
fn killed_drive_goes_passive_and_a_restart_takes_the_corner_back() {
    let steps = 20_000;
    let mut run = Run::new("failsafe");
    run.spawn_all("lockstep", steps, true);
    run.ctl().wait_ready(&ALL, Duration::from_secs(30)).unwrap();
    let mut resources = RunResources::snapshot(&run.id).unwrap();
    assert_eq!(resources.pids.len(), 6, "{resources:?}");
    // children: plant, FL, FR, RL, RR, supervisor.
    let st = run.children[1].kill().unwrap().unwrap();
    assert!(!st.success());
    run.ctl().start().unwrap();
    // Wait for the plant to report the loss, then restart the drive.
    let t0 = std::time::Instant::now();
    loop {
        run.obs.as_ref().unwrap().take(&mut run.seen);
        let ctl = run.ctl();
        ctl.wait(Duration::from_millis(20)).unwrap();
        if ctl.latest(SenderId::Plant).is_some_and(|s| s.lost_drive_samples[0] > 0) {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "the plant never declared drive FL lost");
    }
    let c = common(&run.id, "lockstep", steps, true);
    let fl2 = run.spawn_drive("FL", 2, &c);
    let t0 = std::time::Instant::now();
    while run.ctl().latest(SenderId::DriveFL).is_none_or(|s| s.header.incarnation != 2) {
        run.obs.as_ref().unwrap().take(&mut run.seen);
        run.ctl().wait(Duration::from_millis(20)).unwrap();
        assert!(t0.elapsed() < Duration::from_secs(30), "drive FL 2 never reported");
    }
    resources.merge(RunResources::snapshot(&run.id).unwrap());
    assert_eq!(resources.pids.len(), 7, "{resources:?}");
    run.wait_finished(&ALL, Duration::from_secs(120));
    for (i, ch) in run.children.iter_mut().enumerate() {
        if i != 1 {
            let st = ch.wait_timeout(Duration::from_secs(30)).unwrap();
            assert!(st.is_some_and(|s| s.success()), "{} ({i}) exit: {st:?}", ch.name());
        }
    }
    let ps = *run.ctl().latest(SenderId::Plant).unwrap();
    assert_eq!(ps.lost_drive_samples, [1, 0, 0, 0], "{}", describe(&ps));
    assert_eq!(ps.last_step, steps);
    let fl = *run.ctl().latest(SenderId::DriveFL).unwrap();
    assert_eq!(fl.header.incarnation, 2, "{}", describe(&fl));
    assert_eq!(fl.state, ProcessState::Finished as u32);
    assert!(fl2 > 5);

    // What the plant applied, as the observer saw it (it may have missed
    // samples if it fell behind; every sample seen must be consistent).
    let plant = &run.seen.plant;
    assert!(!plant.is_empty());
    let back = plant
        .iter()
        .find(|s| s.link_drive[0] == LINK_TORQUE && s.header.step > 0)
        .map(|s| s.header.step)
        .expect("the restarted drive took the corner back");
    for s in plant.iter().filter(|s| s.header.step > 0) {
        let k = s.header.step;
        if k < back {
            assert_eq!(s.link_drive[0], LINK_UNPOWERED, "step {k}");
            assert_eq!(s.drive_incarnation[0], 0);
        } else {
            assert_eq!(s.link_drive[0], LINK_TORQUE, "step {k}: once back, the corner stays driven");
            assert_eq!(s.drive_incarnation[0], 2);
            assert_eq!(s.link_torque_nm[0], NullDrive::torque(k - 1, 0));
        }
        for c in 1..4 {
            assert_eq!(s.link_drive[c], LINK_TORQUE, "corner {c} step {k}");
            assert_eq!(s.drive_incarnation[c], 1);
            assert_eq!(s.link_torque_nm[c], NullDrive::torque(k - 1, c));
        }
    }
    assert!(back < steps);
    run.finish(resources);
}

/// Real-time mode paced at 1 kHz: every step is published once, in order;
/// each applied torque is either the drive's answer to the previous step or
/// a held older one (a miss, counted). No timing is asserted.
#[test]
fn realtime_null_model_runs_every_period() {
    let steps = 1500;
    // This checks the exchange, not the watchdog: the test binary runs its
    // pipelines in parallel on two cores, and a drive starved for the
    // preset's 20 periods (it happened once) would be declared lost, its
    // corner unpowered. The watchdog has its own tests (tests/pipeline.rs).
    let preset = PresetCopy::new("rt-null", &[("sim.toml", "realtime_watchdog_ms = 20.0", "realtime_watchdog_ms = 1000.0")]);
    let mut run = Run::new("rt-null");
    let mut c = common(&run.id, "realtime", steps, true);
    c[3] = preset.0.display().to_string();
    run.spawn_all_with(&c);
    run.ctl().wait_ready(&ALL, Duration::from_secs(30)).unwrap();
    let resources = RunResources::snapshot(&run.id).unwrap();
    run.ctl().start().unwrap();
    run.wait_finished(&ALL, Duration::from_secs(60));
    run.wait_exit_ok();
    let ps = *run.ctl().latest(SenderId::Plant).unwrap();
    assert_eq!(ps.last_step, steps, "{}", describe(&ps));
    assert_eq!(ps.steps_done, steps + 1, "{}", describe(&ps));
    let plant = &run.seen.plant;
    let mut last = None;
    let mut misses_seen = 0u64;
    // Whether a corner's drive has had an answer applied yet: until then a
    // miss holds the initial zero torque.
    let mut answered = [false; 4];
    for s in plant {
        let k = s.header.step;
        assert!(last.is_none_or(|l| k > l), "steps in order");
        last = Some(k);
        if k == 0 {
            continue;
        }
        for (c, answered) in answered.iter_mut().enumerate() {
            assert_eq!(s.link_drive[c], LINK_TORQUE);
            let t = s.link_torque_nm[c];
            if t != NullDrive::torque(k - 1, c) {
                misses_seen += 1;
                let held_older = t < NullDrive::torque(k - 1, c) && (t - c as f64 * 0.25).fract() == 0.0;
                let held_initial = !*answered && t == 0.0;
                assert!(held_older || held_initial, "held torque {t} at step {k}, corner {c}");
            }
            *answered |= t != 0.0;
        }
    }
    assert!(misses_seen <= ps.deadline_misses, "{misses_seen} held torques seen, {} misses counted", ps.deadline_misses);
    eprintln!("real-time: {}", describe(&ps));
    run.finish(resources);
}

/// A real-time drive must not depend on the plant's wake-up notification,
/// which can be lost (docs/realtime.md). Here the test
/// is the plant and never notifies: it publishes each step once the drive
/// has answered the one before. The drive answers every step, each found
/// after a wait that ended by its own timeout, and counts them.
#[test]
fn a_real_time_drive_answers_plant_samples_that_come_without_a_notification() {
    let steps = 60u64;
    let mut run = Run::new("unnotified");
    let c = common(&run.id, "realtime", steps, true);
    run.spawn_drive("FL", 1, &c);
    let bus = Bus::open(&run.id, "test-plant").unwrap();
    let tx = bus.publisher(&bus.plant_state().unwrap(), "plant/state").unwrap();
    run.ctl().wait_ready(&[SenderId::DriveFL], Duration::from_secs(30)).unwrap();
    let resources = RunResources::snapshot(&run.id).unwrap();
    // Start is the one notification the drive gets.
    run.ctl().start().unwrap();
    let links = initial_links(Suspension::Savgs);
    for k in 0..=steps {
        let mut s = PlantSample::default();
        s.header.step = k;
        s.header.sim_time_s = k as f64 * 1e-3;
        finish_plant_sample(&mut s, 1, &links, &[0; 4], false);
        tx.send(&s).unwrap();
        let t0 = std::time::Instant::now();
        while run.seen.drives[0].last().is_none_or(|d| d.header.step < k) {
            assert!(t0.elapsed() < Duration::from_secs(20), "no answer to step {k}");
            std::thread::sleep(Duration::from_micros(200));
            run.obs.as_ref().unwrap().take(&mut run.seen);
        }
    }
    run.wait_finished(&[SenderId::DriveFL], Duration::from_secs(30));
    run.wait_exit_ok();
    let answered: Vec<u64> = run.seen.drives[0].iter().map(|d| d.header.step).collect();
    assert_eq!(answered, (0..=steps).collect::<Vec<_>>(), "one answer per step, in order");
    let ds = *run.ctl().latest(SenderId::DriveFL).unwrap();
    assert_eq!(ds.state, ProcessState::Finished as u32, "{}", describe(&ds));
    // Each step is published after the drive's answer to the one before
    // (step 0 after Start), so almost always while the drive waits, and it
    // is never woken: at most one count per step.
    assert!(ds.unnotified_samples >= steps / 2 && ds.unnotified_samples <= steps + 1, "{}", describe(&ds));
    assert_eq!(ds.stale_samples, 0, "{}", describe(&ds));
    eprintln!("without notifications: {}", describe(&ds));
    drop(tx);
    drop(bus);
    run.finish(resources);
}

/// The passive car: only the plant runs, every link Locked, nothing waited for.
#[test]
fn passive_case_runs_the_plant_alone() {
    let steps = 300;
    let mut run = Run::new("passive");
    let c = common_case(&run.id, "lockstep", "passive", steps, true);
    run.children.push(run.launcher.spawn("savgs-plant", &c).unwrap());
    run.ctl().wait_ready(&[SenderId::Plant], Duration::from_secs(30)).unwrap();
    let resources = RunResources::snapshot(&run.id).unwrap();
    run.ctl().start().unwrap();
    run.wait_finished(&[SenderId::Plant], Duration::from_secs(60));
    run.wait_exit_ok();
    let plant = &run.seen.plant;
    assert_eq!(plant.iter().map(|s| s.header.step).collect::<Vec<_>>(), (0..=steps).collect::<Vec<_>>());
    assert!(plant.iter().all(|s| s.link_drive == [savgs_ipc_types::LINK_LOCKED; 4] && s.drive_incarnation == [0; 4]));
    run.finish(resources);
}

/// A supervisor killed before Start: the plant declares its reference of
/// step 0 lost and stops waiting for it; from the step that would use it on,
/// every drive gets no reference (and says so in its samples).
#[test]
fn lost_supervisor_gives_the_drives_no_reference() {
    let steps = 200;
    let mut run = Run::new("sup-lost");
    run.spawn_all("lockstep", steps, true);
    run.ctl().wait_ready(&ALL, Duration::from_secs(30)).unwrap();
    let resources = RunResources::snapshot(&run.id).unwrap();
    run.children[5].kill().unwrap();
    run.ctl().start().unwrap();
    let alive = &ALL[..5];
    run.wait_finished(alive, Duration::from_secs(60));
    for ch in run.children.iter_mut().take(5) {
        let st = ch.wait_timeout(Duration::from_secs(30)).unwrap();
        assert!(st.is_some_and(|s| s.success()), "{} exit: {st:?}", ch.name());
    }
    let ps = *run.ctl().latest(SenderId::Plant).unwrap();
    assert_eq!(ps.lost_reference_samples, 1, "{}", describe(&ps));
    assert_eq!(ps.lost_drive_samples, [0; 4], "{}", describe(&ps));
    // d = 1: step 0 uses the initial reference, every later step none.
    for (c, ds) in run.seen.drives.iter().enumerate() {
        assert_eq!(ds.len() as u64, steps + 1, "drive {c}");
        for s in ds {
            let expect_valid = s.header.step == 0;
            assert_eq!(s.reference_valid == 1, expect_valid, "drive {c} step {}", s.header.step);
        }
    }
    assert!(run.seen.plant.iter().all(|s| (s.reference_valid == 1) == (s.header.step == 0)));
    let fl = *run.ctl().latest(SenderId::DriveFL).unwrap();
    assert_eq!(fl.lost_reference_samples, steps, "{}", describe(&fl));
    run.finish(resources);
}

/// Bad input never panics: one line naming the process on stderr, exit 1
/// (clap's usage errors exit 2).
#[test]
fn bad_arguments_fail_with_one_line_naming_the_process() {
    let launcher = savgs_shell::Launcher::new().unwrap();
    let run = unique_run("badargs");
    let check = |bin: &str, args: Vec<String>, code: i32, starts: &str| {
        let out = std::process::Command::new(launcher.binary(bin)).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{bin} {args:?}: {err}");
        if code == 1 {
            assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
        }
        assert!(err.starts_with(starts), "{bin}: {err}");
    };
    let mut a = common(&run, "lockstep", 10, true);
    a[1] = "bad id".into();
    check("savgs-plant", a, 1, "plant: run id `bad id`");
    let mut a = vec!["--corner".to_string(), "RL".to_string()];
    a.extend(common(&run, "lockstep", 10, true));
    a[5] = "/nonexistent/preset".into();
    check("savgs-drive", a, 1, "drive RL: /nonexistent/preset/vehicle.toml");
    let mut a = vec!["--corner".to_string(), "XX".to_string()];
    a.extend(common(&run, "lockstep", 10, true));
    check("savgs-drive", a, 2, "error: invalid value 'XX'");
    let mut a = vec!["--offset".to_string(), "on".to_string()];
    a.extend(common(&run, "lockstep", 10, true));
    check("savgs-supervisor", a, 1, "supervisor: --offset on contradicts --case savgs");
    let a = common_case(&run, "lockstep", "passive", 10, true);
    let mut d = vec!["--corner".to_string(), "FL".to_string()];
    d.extend(a);
    check("savgs-drive", d, 1, "drive FL: the passive case has no drives");
    let resources = RunResources::snapshot(&run).unwrap();
    assert!(resources.services.is_empty() && resources.nodes.is_empty(), "{resources:?}");
    // A process that failed after opening its node leaves the run's domain
    // (iceoryx2's node counter, the root directory) for cleanup_run.
    savgs_shell::cleanup_run(&run).unwrap();
    let left = resources.leftovers();
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// SIGTERM stops a process cleanly (exit 0, Finished); a process whose
/// parent dies stops by itself (PR_SET_PDEATHSIG + getppid check), reports
/// Failed with ParentDied and leaves no node behind.
#[test]
fn sigterm_and_parent_death_stop_the_processes() {
    let mut run = Run::new("signals");
    let c = common(&run.id, "lockstep", 100, true);
    run.children.push(run.launcher.spawn("savgs-plant", &c).unwrap());
    // The drive's parent is a shell that exits after a second.
    let mut args = vec!["--corner".to_string(), "RR".to_string()];
    args.extend(c.iter().cloned());
    let drive = run.launcher.binary("savgs-drive");
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    let script = format!("SAVGS_PARENT_PID=$$ '{}' {} & sleep 1", drive.display(), quoted.join(" "));
    let mut sh = std::process::Command::new("sh").arg("-c").arg(script).spawn().unwrap();
    run.ctl().wait_ready(&[SenderId::Plant, SenderId::DriveRR], Duration::from_secs(30)).unwrap();
    sh.wait().unwrap();
    let t0 = std::time::Instant::now();
    loop {
        run.ctl().wait(Duration::from_millis(20)).unwrap();
        let rr = run.ctl().latest(SenderId::DriveRR).copied().unwrap();
        if rr.state == ProcessState::Failed as u32 {
            assert_eq!(rr.error_code, savgs_ipc_types::ErrorCode::ParentDied as u32, "{}", describe(&rr));
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "drive RR ignored its parent's death: {}", describe(&rr));
    }
    run.children[0].terminate().unwrap();
    let st = run.children[0].wait_timeout(Duration::from_secs(30)).unwrap();
    assert!(st.is_some_and(|s| s.success()), "plant after SIGTERM: {st:?}");
    run.ctl().poll().unwrap();
    assert_eq!(run.ctl().latest(SenderId::Plant).unwrap().state, ProcessState::Finished as u32);
    // The orphaned drive exits by itself: its node goes.
    let t0 = std::time::Instant::now();
    while RunResources::snapshot(&run.id).unwrap().nodes.iter().any(|n| n.0.ends_with("drive-RR")) {
        assert!(t0.elapsed() < Duration::from_secs(30), "drive RR still alive");
        std::thread::sleep(Duration::from_millis(20));
    }
    let resources = RunResources::snapshot(&run.id).unwrap();
    run.finish(resources);
}

/// A process that cannot load its preset reports Failed (Config) on the
/// run's status service, so the readiness wait fails at once, naming it.
#[test]
fn config_error_fails_the_readiness_wait() {
    let mut run = Run::new("cfgfail");
    let mut c = common(&run.id, "lockstep", 10, true);
    c[3] = "/nonexistent/preset".into();
    run.spawn_drive("RL", 1, &c);
    let e = run.ctl().wait_ready(&[SenderId::DriveRL], Duration::from_secs(60)).unwrap_err();
    match e {
        savgs_shell::RunControlError::Failed { who, code, .. } => {
            assert_eq!(who, "drive RL");
            assert_eq!(code, Some(savgs_ipc_types::ErrorCode::Config));
        }
        other => panic!("{other}"),
    }
    let st = run.children[0].wait_timeout(Duration::from_secs(30)).unwrap();
    assert_eq!(st.and_then(|s| s.code()), Some(1));
    let resources = RunResources::snapshot(&run.id).unwrap();
    run.finish(resources);
}

/// A stall of the whole machine (every process of the run stopped with
/// SIGSTOP for longer than the lock-step deadline, the plant continued
/// first) is not blamed on any drive: the plant sees that it did not run
/// itself and extends the deadlines.
#[test]
fn a_machine_wide_stall_is_not_a_lost_drive() {
    let steps = 200_000;
    let mut run = Run::new("stall");
    run.spawn_all("lockstep", steps, true);
    run.ctl().wait_ready(&ALL, Duration::from_secs(30)).unwrap();
    let resources = RunResources::snapshot(&run.id).unwrap();
    run.ctl().start().unwrap();
    std::thread::sleep(Duration::from_millis(200));
    let pids: Vec<i32> = run.children.iter().map(|c| c.pid().unwrap() as i32).collect();
    let signal = |pid: i32, sig: i32| {
        // SAFETY: kill on our own children's pids with a valid signal.
        assert_eq!(unsafe { libc::kill(pid, sig) }, 0);
    };
    for &p in &pids {
        signal(p, libc::SIGSTOP);
    }
    let deadline = savgs_config::Preset::load(&root().join(savgs_config::DEFAULT_PRESET_DIR)).unwrap().sim.lockstep_deadline_s;
    std::thread::sleep(Duration::from_secs_f64(deadline * 2.0 + 0.2));
    signal(pids[0], libc::SIGCONT);
    std::thread::sleep(Duration::from_millis(20));
    for &p in &pids[1..] {
        signal(p, libc::SIGCONT);
    }
    // The rest of the run is not needed: stop it.
    std::thread::sleep(Duration::from_millis(200));
    run.ctl().stop().unwrap();
    for ch in &mut run.children {
        let st = ch.wait_timeout(Duration::from_secs(30)).unwrap();
        assert!(st.is_some_and(|s| s.success()), "{} exit: {st:?}", ch.name());
    }
    run.ctl().poll().unwrap();
    let ps = *run.ctl().latest(SenderId::Plant).unwrap();
    assert!(ps.last_step > 0 && ps.last_step < steps, "{}", describe(&ps));
    assert_eq!(ps.lost_drive_samples, [0; 4], "{}", describe(&ps));
    assert_eq!(ps.lost_reference_samples, 0, "{}", describe(&ps));
    run.finish(resources);
}

/// A supervisor restarted (incarnation 2) after being declared lost: the
/// plant accepts it again and the drives get references again.
#[test]
fn restarted_supervisor_resumes_the_references() {
    let steps = 20_000;
    let mut run = Run::new("sup-restart");
    run.spawn_all("lockstep", steps, true);
    run.ctl().wait_ready(&ALL, Duration::from_secs(30)).unwrap();
    let mut resources = RunResources::snapshot(&run.id).unwrap();
    run.children[5].kill().unwrap();
    run.ctl().start().unwrap();
    let t0 = std::time::Instant::now();
    while run.ctl().latest(SenderId::Plant).is_none_or(|s| s.lost_reference_samples == 0) {
        run.obs.as_ref().unwrap().take(&mut run.seen);
        run.ctl().wait(Duration::from_millis(20)).unwrap();
        assert!(t0.elapsed() < Duration::from_secs(30), "the plant never declared the supervisor lost");
    }
    let mut c = common(&run.id, "lockstep", steps, true);
    c.extend(["--incarnation".to_string(), "2".to_string()]);
    run.children.push(run.launcher.spawn("savgs-supervisor", &c).unwrap());
    let t0 = std::time::Instant::now();
    while run.ctl().latest(SenderId::Supervisor).is_none_or(|s| s.header.incarnation != 2) {
        run.obs.as_ref().unwrap().take(&mut run.seen);
        run.ctl().wait(Duration::from_millis(20)).unwrap();
        assert!(t0.elapsed() < Duration::from_secs(30), "supervisor 2 never reported");
    }
    resources.merge(RunResources::snapshot(&run.id).unwrap());
    let who: Vec<SenderId> = ALL.to_vec();
    run.wait_finished(&who, Duration::from_secs(120));
    let ps = *run.ctl().latest(SenderId::Plant).unwrap();
    assert_eq!(ps.lost_reference_samples, 1, "{}", describe(&ps));
    assert_eq!(ps.lost_drive_samples, [0; 4], "{}", describe(&ps));
    // Once the plant has a reference again, it stays valid, and the drives
    // use references of incarnation 2's making (10 * step + corner).
    let plant = &run.seen.plant;
    let back = plant.iter().find(|s| s.header.step > 0 && s.reference_valid == 1).map(|s| s.header.step).expect("references resumed");
    assert!(plant.iter().filter(|s| s.header.step >= back).all(|s| s.reference_valid == 1));
    for (c, ds) in run.seen.drives.iter().enumerate() {
        for s in ds.iter().filter(|s| s.header.step >= back) {
            assert_eq!(s.reference_valid, 1, "drive {c} step {}", s.header.step);
            assert_eq!(s.reference_in_rad, NullSupervisor::reference(s.header.step - 1, c));
        }
    }
    // Every process but the killed supervisor (index 5) exits cleanly.
    for (i, ch) in run.children.iter_mut().enumerate().filter(|(i, _)| *i != 5) {
        let st = ch.wait_timeout(Duration::from_secs(30)).unwrap();
        assert!(st.is_some_and(|s| s.success()), "{} ({i}) exit: {st:?}", ch.name());
    }
    run.finish(resources);
}

/// Every process pinned to CPU 0 (`--cpu 0`): the same exchange, step for step.
#[test]
fn lockstep_pinned_to_one_cpu_exchanges_every_step() {
    let steps = 400;
    let mut run = Run::new("pinned");
    let mut c = common(&run.id, "lockstep", steps, true);
    c.extend(["--cpu".to_string(), "0".to_string()]);
    run.spawn_all_with(&c);
    run.ctl().wait_ready(&ALL, Duration::from_secs(30)).unwrap();
    let resources = RunResources::snapshot(&run.id).unwrap();
    run.ctl().start().unwrap();
    run.wait_finished(&ALL, Duration::from_secs(60));
    run.wait_exit_ok();
    check_null_exchange(steps, &run.seen);
    run.finish(resources);
}

/// The domain of a run whose processes were all SIGKILLed (its orchestrator
/// among them, so nobody ran cleanup_run) is removed by the next start's
/// cleanup_stale_domains; a domain with a live node is kept.
#[test]
fn stale_domains_of_killed_runs_are_removed_and_live_ones_kept() {
    let mut run = Run::new("stale");
    let c = common(&run.id, "lockstep", 100, true);
    run.children.push(run.launcher.spawn("savgs-plant", &c).unwrap());
    run.ctl().wait_ready(&[SenderId::Plant], Duration::from_secs(30)).unwrap();
    let root = run.id.iox_root();
    assert!(root.is_dir(), "{}", root.display());
    // Live nodes (the plant, our RunControl): kept, however old.
    let removed = savgs_shell::cleanup_stale_domains(Duration::ZERO).unwrap();
    assert!(!removed.iter().any(|d| d.root == root), "a live domain was removed: {removed:?}");
    assert!(root.is_dir());
    // The plant dies without cleaning up; our own nodes close; nobody runs cleanup_run.
    run.children[0].kill().unwrap();
    run.children.clear();
    run.ctl = None;
    run.obs = None;
    assert!(root.is_dir(), "the domain should outlive a killed run");
    // Younger than min_age: kept (a run that is starting looks the same).
    let removed = savgs_shell::cleanup_stale_domains(Duration::from_secs(3600)).unwrap();
    assert!(!removed.iter().any(|d| d.root == root), "{removed:?}");
    std::thread::sleep(Duration::from_millis(1200));
    let removed = savgs_shell::cleanup_stale_domains(Duration::from_secs(1)).unwrap();
    let mine = removed.iter().find(|d| d.root == root).unwrap_or_else(|| panic!("{removed:?}"));
    assert!(mine.root_removed && mine.shm_files > 0, "{mine:?}");
    assert!(!root.exists());
    let prefix = run.id.shm_prefix();
    let left: Vec<String> = std::fs::read_dir("/dev/shm")
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(&prefix))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// A drive the orchestrator reports dead (RunControl::source_lost, sent when
/// it sees the process exit) is lost at once: with a lock-step deadline of a
/// minute, the plant still declares the corner lost and runs it unpowered
/// within the test's 30 s, which only the report can have caused.
#[test]
fn a_drive_reported_dead_is_lost_at_once_not_at_the_deadline() {
    let steps = 5_000;
    let preset = PresetCopy::new("reported-dead", &[("sim.toml", "lockstep_deadline_ms = 500.0", "lockstep_deadline_ms = 60000.0")]);
    let mut run = Run::new("reported-dead");
    let mut c = common(&run.id, "lockstep", steps, true);
    c[3] = preset.0.display().to_string();
    run.spawn_all_with(&c);
    run.ctl().wait_ready(&ALL, Duration::from_secs(30)).unwrap();
    let resources = RunResources::snapshot(&run.id).unwrap();
    run.ctl().start().unwrap();
    // Let the exchange run, then kill drive FL (children: plant, FL, ...) and report it.
    let t0 = std::time::Instant::now();
    while !run.ctl().latest(SenderId::Plant).is_some_and(|s| s.last_step != u64::MAX && s.last_step > 100) {
        run.ctl().wait(Duration::from_millis(20)).unwrap();
        assert!(t0.elapsed() < Duration::from_secs(30), "the plant never got going");
    }
    run.children[1].kill().unwrap();
    run.ctl().source_lost(SenderId::DriveFL, 1).unwrap();
    let others = [SenderId::Plant, SenderId::DriveFR, SenderId::DriveRL, SenderId::DriveRR, SenderId::Supervisor];
    run.wait_finished(&others, Duration::from_secs(30));
    let ps = *run.ctl().latest(SenderId::Plant).unwrap();
    assert_eq!(ps.lost_drive_samples, [1, 0, 0, 0], "{}", describe(&ps));
    assert_eq!(ps.last_step, steps, "{}", describe(&ps));
    let plant = &run.seen.plant;
    let last = plant.iter().max_by_key(|s| s.header.step).expect("plant samples seen");
    assert_eq!(last.link_drive[0], LINK_UNPOWERED, "FL at the end: {:?}", last.link_drive);
    assert_eq!(&last.link_drive[1..], &[LINK_TORQUE; 3]);
    run.finish(resources);
}
