//! The IPC floor: the project's own lock-step exchange (plant, four drives,
//! supervisor, each a process, with the real samples, events and waits) with
//! `--null-model`, i.e. no physics. Prints cycles/s and the p50/p99/max cycle
//! time (between consecutive plant samples' send stamps) for the binaries
//! unpinned and all pinned to CPU 0.
//!
//! `cargo build --release && cargo bench -p savgs-shell`
//! (`IPC_FLOOR_STEPS` sets the steps per configuration, default 20000).

use savgs_config::Corner;
use savgs_ipc_types::{PlantSample, SenderId};
use savgs_shell::bus::{Bus, MAX_BUFFER};
use savgs_shell::control::describe;
use savgs_shell::{cleanup_run, Launcher, RunControl, RunId};
use std::path::PathBuf;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

const ALL: [SenderId; 6] = [SenderId::Plant, SenderId::DriveFL, SenderId::DriveFR, SenderId::DriveRL, SenderId::DriveRR, SenderId::Supervisor];

struct Figures {
    cycles_per_s: f64,
    p50_us: f64,
    p99_us: f64,
    max_us: f64,
    samples: usize,
}

fn run_once(label: &str, steps: u64, cpu: Option<usize>) -> Result<Figures, Box<dyn std::error::Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let ns = SystemTime::now().duration_since(UNIX_EPOCH)?.subsec_nanos();
    let run = RunId::new(&format!("bench-{label}-{}-{ns}", std::process::id()))?;
    let mut ctl = RunControl::open(&run)?;
    let bus = Bus::open(&run, "bench-observer")?;
    let rx = bus.subscriber::<PlantSample>(&bus.plant_state()?, MAX_BUFFER, "plant/state")?;
    let mut common: Vec<String> = vec![
        "--run-id".into(),
        run.to_string(),
        "--preset".into(),
        root.join(savgs_config::DEFAULT_PRESET_DIR).display().to_string(),
        "--maneuver".into(),
        root.join("config/maneuvers/m1.toml").display().to_string(),
        "--steps".into(),
        steps.to_string(),
        "--null-model".into(),
    ];
    if let Some(c) = cpu {
        common.extend(["--cpu".into(), c.to_string()]);
    }
    let launcher = Launcher::new()?;
    let mut children = vec![launcher.spawn("savgs-plant", &common)?];
    for c in Corner::ALL {
        let mut a = vec!["--corner".to_string(), c.name().to_string()];
        a.extend(common.iter().cloned());
        children.push(launcher.spawn("savgs-drive", &a)?);
    }
    children.push(launcher.spawn("savgs-supervisor", &common)?);
    ctl.wait_ready(&ALL, Duration::from_secs(30))?;
    let mut stamps: Vec<u64> = Vec::with_capacity(steps as usize + 1);
    let t0 = Instant::now();
    ctl.start()?;
    let mut last = None;
    let mut gaps = 0u64;
    loop {
        rx.drain(|s| {
            if last.is_some_and(|l: u64| s.header.step != l + 1) {
                gaps += 1;
            }
            last = Some(s.header.step);
            stamps.push(s.header.send_time_ns);
        })?;
        if ctl.latest(SenderId::Plant).is_some_and(|s| s.state == savgs_ipc_types::ProcessState::Finished as u32) {
            break;
        }
        ctl.wait(Duration::from_millis(10))?;
        if t0.elapsed() > Duration::from_secs(300) {
            return Err("timeout".into());
        }
    }
    let wall = t0.elapsed();
    rx.drain(|s| stamps.push(s.header.send_time_ns))?;
    let plant = *ctl.latest(SenderId::Plant).ok_or("no plant status")?;
    ctl.stop()?;
    for ch in &mut children {
        ch.wait_timeout(Duration::from_secs(10))?;
    }
    drop(children);
    drop(rx);
    drop(bus);
    drop(ctl);
    cleanup_run(&run)?;
    if gaps > 0 {
        eprintln!("{label}: the observer missed samples in {gaps} places (cycle figures from the rest)");
    }
    let mut dt: Vec<u64> = stamps.windows(2).map(|w| w[1].saturating_sub(w[0])).collect();
    dt.sort_unstable();
    let q = |p: f64| dt[((dt.len() - 1) as f64 * p) as usize] as f64 / 1e3;
    eprintln!("{label}: {}", describe(&plant));
    Ok(Figures {
        cycles_per_s: steps as f64 / wall.as_secs_f64(),
        p50_us: q(0.5),
        p99_us: q(0.99),
        max_us: *dt.last().unwrap_or(&0) as f64 / 1e3,
        samples: dt.len(),
    })
}

fn main() {
    // `cargo bench` passes --bench; nothing else is taken.
    let steps: u64 = std::env::var("IPC_FLOOR_STEPS").ok().and_then(|v| v.parse().ok()).unwrap_or(20_000);
    let cpus = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    println!("ipc floor: lock-step, plant + 4 drives + supervisor, --null-model, {steps} steps, {cpus} CPUs");
    println!("{:<22} {:>12} {:>10} {:>10} {:>10} {:>9}", "config", "cycles/s", "p50 us", "p99 us", "max us", "cycles");
    for (label, cpu) in [("unpinned", None), ("all-on-cpu0", Some(0))] {
        match run_once(label, steps, cpu) {
            Ok(f) => println!("{label:<22} {:>12.0} {:>10.1} {:>10.1} {:>10.1} {:>9}", f.cycles_per_s, f.p50_us, f.p99_us, f.max_us, f.samples),
            Err(e) => {
                eprintln!("{label}: {e}");
                std::process::exit(1);
            }
        }
    }
}
