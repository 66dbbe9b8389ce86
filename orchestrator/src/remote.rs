//! A drive on another host (`savgs run --remote drive:FL`): the drive runs
//! in an iceoryx2 domain of its own (`--host`, [`RunId::on_host`]), and two
//! Zenoh link tunnels (the `iox2-link-tunnel-zenoh` binary of
//! iceoryx2-integrations-zenoh-link-tunnel-cli, one per domain, loopback
//! only) carry the run's samples and events between the domains.
//!
//! The tunnel bridges a service that exists on both sides ("exported" from
//! each, iceoryx2-link-tunnel 0.10 src/resolver.rs:71-79) with the settings
//! the service has there; one it knows only from the other side it creates
//! with iceoryx2's default settings (src/resolver.rs:87-92), which the run's
//! processes would then fail to open with theirs. So before a tunnel starts,
//! this process opens every bridged service in both domains with the run's
//! settings and holds them for the run. Publish-subscribe samples and event
//! notifications are both carried (src/relay/publish_subscribe.rs,
//! src/relay/event.rs; iceoryx2-link 0.10 src/bridge/mod.rs:200-201
//! propagates the samples before the events, so a woken process finds its
//! sample). See docs/remote.md.

use crate::error::Error;
use crate::runner::CaseSpec;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use savgs_config::Corner;
use savgs_shell::{Bus, ChildProcess, RunId};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The tunnel's binary, from `cargo install iceoryx2-integrations-zenoh-link-tunnel-cli`.
pub const TUNNEL_BIN: &str = "iox2-link-tunnel-zenoh";
/// The version scripts/setup installs (the one matching iceoryx2 0.10).
pub const TUNNEL_VERSION: &str = "0.10.0";
/// Overrides where the tunnel's binary is looked for.
pub const TUNNEL_BIN_ENV: &str = "SAVGS_TUNNEL_BIN";
/// How often a tunnel looks for work when no event woke it [ms]: a sample
/// without a notification (the hello) still crosses within this.
const TUNNEL_POLL_MS: u64 = 10;

/// Where the tunnel's binary is: `SAVGS_TUNNEL_BIN`, else the PATH, else
/// cargo's bin directory (`$CARGO_HOME/bin`, `~/.cargo/bin`).
pub fn tunnel_binary() -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os(TUNNEL_BIN_ENV) {
        let p = PathBuf::from(p);
        return if p.is_file() { Ok(p) } else { Err(format!("{TUNNEL_BIN_ENV} = {}: no such file", p.display())) };
    }
    let mut dirs: Vec<PathBuf> = std::env::var_os("PATH").map(|p| std::env::split_paths(&p).collect()).unwrap_or_default();
    if let Some(c) = std::env::var_os("CARGO_HOME") {
        dirs.push(PathBuf::from(c).join("bin"));
    }
    if let Some(h) = std::env::var_os("HOME") {
        dirs.push(PathBuf::from(h).join(".cargo/bin"));
    }
    dirs.iter().map(|d| d.join(TUNNEL_BIN)).find(|p| p.is_file()).ok_or_else(|| {
        format!(
            "the Zenoh link tunnel `{TUNNEL_BIN}` is not installed (not on the PATH nor in ~/.cargo/bin): run scripts/setup, or `cargo install --locked --version {TUNNEL_VERSION} iceoryx2-integrations-zenoh-link-tunnel-cli`, or set {TUNNEL_BIN_ENV}"
        )
    })
}

/// `--remote ROLE[@ENDPOINT]`: a drive (`drive:FL` ... `drive:RR`) and, for
/// a drive on another machine, the zenoh endpoint this machine's tunnel
/// listens on (`drive:FL@tcp/192.0.2.10:7447`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RemoteRole {
    pub corner: Corner,
    /// Another machine: savgs starts only the plant's tunnel, listening
    /// here, and the far machine runs `savgs remote-host`. None: both
    /// domains on this machine, over loopback.
    pub listen: Option<String>,
}

/// `--remote ROLE[@ENDPOINT]`.
pub fn parse_remote(s: &str) -> Result<RemoteRole, String> {
    let (role, listen) = match s.split_once('@') {
        Some((r, e)) => (r, Some(parse_listen_endpoint(e)?)),
        None => (s, None),
    };
    match crate::external::parse_role(role) {
        Ok(sender) => sender
            .corner_index()
            .map(|c| RemoteRole { corner: Corner::ALL[c], listen })
            .ok_or_else(|| format!("`{role}`: only a drive can run on another host (drive:FL, drive:FR, drive:RL or drive:RR)")),
        Err(e) => Err(e),
    }
}

/// A zenoh TCP endpoint to listen on: `tcp/ADDRESS:PORT`, ADDRESS an IP
/// address of this machine (or 0.0.0.0, every interface) and PORT fixed
/// (the far machine must know it).
pub fn parse_listen_endpoint(e: &str) -> Result<String, String> {
    let addr = e.strip_prefix("tcp/").ok_or_else(|| format!("`{e}`: expected a zenoh TCP endpoint, tcp/ADDRESS:PORT (e.g. tcp/192.0.2.10:7447)"))?;
    let sock: std::net::SocketAddr = addr.parse().map_err(|_| format!("`{e}`: `{addr}` is not an IP address and port (e.g. tcp/192.0.2.10:7447)"))?;
    if sock.port() == 0 {
        return Err(format!("`{e}`: give a fixed port, not 0: the far machine connects to it"));
    }
    Ok(format!("tcp/{sock}"))
}

/// A zenoh TCP endpoint to connect to: `tcp/HOST:PORT`, HOST an IP address
/// or a name.
pub fn parse_connect_endpoint(e: &str) -> Result<String, String> {
    let addr = e.strip_prefix("tcp/").ok_or_else(|| format!("`{e}`: expected a zenoh TCP endpoint, tcp/HOST:PORT (e.g. tcp/192.0.2.10:7447)"))?;
    match addr.rsplit_once(':') {
        Some((host, port)) if !host.is_empty() && port.parse::<u16>().is_ok_and(|p| p != 0) => Ok(e.to_string()),
        _ => Err(format!("`{e}`: expected tcp/HOST:PORT with a port from 1 to 65535 (e.g. tcp/192.0.2.10:7447)")),
    }
}

/// The host name of the domain a remote drive runs in: its corner (`FL`).
pub fn host_of(corner: Corner) -> &'static str {
    corner.name()
}

/// The run's services the tunnels carry for a drive at `corner` on another
/// host (the drive's plant samples, wake-ups, references, control, status and
/// hello one way; its samples, inbox notifications, status and hello the
/// other), and the probe that tells that both tunnels are up.
fn bridged_services(run: &RunId, corner: Corner) -> Vec<String> {
    vec![
        run.plant_state(),
        run.drive_state(corner),
        run.reference(),
        run.status(),
        run.control(),
        run.hello(),
        run.wake(),
        run.inbox(),
        probe_service(run),
    ]
}

/// A pub-sub of u64 only the orchestrator uses: see [`Remote::probe`].
fn probe_service(run: &RunId) -> String {
    format!("{}tunnel/probe", run.prefix())
}

/// The bridged services, opened with the run's settings and held, in one
/// domain; and the probe's ports there.
pub(crate) struct Held {
    probe_tx: Publisher<ipc::Service, u64, ()>,
    probe_rx: Subscriber<ipc::Service, u64, ()>,
    _factories: Vec<Box<dyn std::any::Any>>,
    // Last: the node outlives its ports.
    _bus: Bus,
}

impl Held {
    pub(crate) fn open(run: &RunId, corner: Corner) -> Result<Held, String> {
        let bus = Bus::open(run, "orchestrator-tunnel").map_err(|e| e.to_string())?;
        let s = |e: savgs_shell::IpcError| e.to_string();
        let factories: Vec<Box<dyn std::any::Any>> = vec![
            Box::new(bus.plant_state().map_err(s)?),
            Box::new(bus.drive_state(corner).map_err(s)?),
            Box::new(bus.reference().map_err(s)?),
            Box::new(bus.status().map_err(s)?),
            Box::new(bus.control().map_err(s)?),
            Box::new(bus.hello().map_err(s)?),
            Box::new(bus.wake().map_err(s)?),
            Box::new(bus.inbox().map_err(s)?),
            Box::new(bus.status_event().map_err(s)?),
        ];
        let name = probe_service(run);
        let service_name = ServiceName::new(&name).map_err(|e| format!("service name {name}: {e:?}"))?;
        let probe = bus
            .node()
            .service_builder(&service_name)
            .publish_subscribe::<u64>()
            .max_publishers(2)
            .max_subscribers(2)
            .subscriber_max_buffer_size(16)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create()
            .map_err(|e| format!("open service {name}: {e:?}"))?;
        let probe_tx = probe.publisher_builder().create().map_err(|e| format!("publisher {name}: {e:?}"))?;
        let probe_rx = probe.subscriber_builder().buffer_size(16).create().map_err(|e| format!("subscriber {name}: {e:?}"))?;
        let mut factories = factories;
        factories.push(Box::new(probe));
        Ok(Held { probe_tx, probe_rx, _factories: factories, _bus: bus })
    }

    pub(crate) fn send(&self, v: u64) -> Result<(), String> {
        self.probe_tx.send_copy(v).map(|_| ()).map_err(|e| format!("probe send: {e:?}"))
    }

    /// The probe values that arrived since the last call.
    pub(crate) fn take(&self) -> Result<Vec<u64>, String> {
        let mut v = Vec::new();
        while let Some(s) = self.probe_rx.receive().map_err(|e| format!("probe receive: {e:?}"))? {
            v.push(*s.payload());
        }
        Ok(v)
    }
}

/// Stands for the plant machine's address in the far command when the
/// tunnel listens on every interface (0.0.0.0).
const FAR_ADDRESS: &str = "ADDRESS";

/// The command that starts the drive's side on the far machine:
/// `savgs remote-host --connect ENDPOINT --run-id ID --corner C -- ARGS`,
/// ARGS the drive's arguments but those remote-host sets itself (run id,
/// corner, host) and the CPU to pin to (this machine's); the preset and
/// manoeuvre as absolute paths (the far machine needs the same files there).
pub(crate) fn far_command(listen: &str, corner: Corner, bin_dir: &Path, drive_args: &[OsString]) -> String {
    let connect = match listen.strip_prefix("tcp/").and_then(|a| a.parse::<std::net::SocketAddr>().ok()) {
        Some(a) if a.ip().is_unspecified() => format!("tcp/{FAR_ADDRESS}:{}", a.port()),
        _ => listen.to_string(),
    };
    let mut run_id = String::new();
    let mut rest: Vec<String> = Vec::new();
    let mut it = drive_args.iter().map(|a| a.to_string_lossy().into_owned());
    while let Some(a) = it.next() {
        match a.as_str() {
            "--run-id" => run_id = it.next().unwrap_or_default(),
            "--corner" | "--host" | "--cpu" => {
                it.next();
            }
            "--preset" | "--maneuver" => {
                let v = it.next().unwrap_or_default();
                let abs = Path::new(&v).canonicalize().map_or(v, |p| p.display().to_string());
                rest.extend([a, abs]);
            }
            _ => rest.push(a),
        }
    }
    let q = crate::external::quote;
    let mut parts = vec![
        q(&bin_dir.join("savgs").display().to_string()),
        "remote-host".into(),
        "--connect".into(),
        q(&connect),
        "--run-id".into(),
        q(&run_id),
        "--corner".into(),
        corner.name().into(),
        "--".into(),
    ];
    parts.extend(rest.iter().map(|a| q(a)));
    parts.join(" ")
}

/// One tunnel process: the plant's side or the remote host's.
pub(crate) struct Tunnel {
    /// `plant`, `FL`: the host whose domain it bridges.
    host: String,
    pub(crate) child: ChildProcess,
    pub(crate) log: PathBuf,
    /// The zenoh endpoint it listens on or connects to.
    endpoint: String,
    /// Set once its exit was reported.
    exited: bool,
}

impl Tunnel {
    pub(crate) fn describe(&self) -> String {
        format!("the Zenoh link tunnel of host {} (pid {}, {})", self.host, self.child.pid().map_or("?".into(), |p| p.to_string()), self.endpoint)
    }

    pub(crate) fn tail(&self) -> String {
        let text = std::fs::read_to_string(&self.log).unwrap_or_default();
        let lines: Vec<&str> = text.lines().rev().take(3).collect();
        lines.into_iter().rev().collect::<Vec<_>>().join(" / ")
    }

    /// Writes the iceoryx2 configuration of `run`'s domain and the zenoh
    /// configuration under `dir` and starts the tunnel there: the plant's
    /// side (`plant_side`) listens on `endpoint`, the drive's host's side
    /// connects to it. Its output goes to `<proc_dir>/tunnel-<host>.log`.
    pub(crate) fn start(dir: &Path, proc_dir: &Path, run: &RunId, corner: Corner, plant_side: bool, endpoint: &str) -> Result<Tunnel, String> {
        let bin = tunnel_binary()?;
        let host = if plant_side { "plant" } else { host_of(corner) };
        write_iceoryx_config(dir, run)?;
        // Absolute: the tunnel runs in `dir` and reads the file from there.
        let dir = &dir.canonicalize().map_err(|e| format!("{}: {e}", dir.display()))?;
        let zfile = dir.join("zenoh.json5");
        let z = if plant_side { zenoh_config(Some(endpoint), None) } else { zenoh_config(None, Some(endpoint)) };
        std::fs::write(&zfile, z).map_err(|e| format!("{}: {e}", zfile.display()))?;
        let mut args: Vec<String> = vec!["--zenoh-config".into(), zfile.display().to_string()];
        for s in bridged_services(run, corner) {
            args.extend(["--allow".into(), s]);
        }
        // Woken by the peer's data, by the notifications of what goes to the
        // peer (the plant's side: plant samples, references and control on
        // plant/wake; the drive's side: its samples on plant/inbox and its
        // status), and every TUNNEL_POLL_MS for samples that come without
        // one (hello). Each wake-up costs the tunnel a discovery pass over
        // the domain's services, so no more.
        args.extend(["--reactive".into(), "--poll".into(), TUNNEL_POLL_MS.to_string()]);
        let listeners = if plant_side { vec![run.wake()] } else { vec![run.inbox(), run.status()] };
        for l in listeners {
            args.extend(["--listener".into(), l]);
        }
        std::fs::create_dir_all(proc_dir).map_err(|e| format!("{}: {e}", proc_dir.display()))?;
        let log = proc_dir.join(format!("tunnel-{host}.log"));
        let child = savgs_shell::launch::spawn_program(TUNNEL_BIN, &bin, &args, dir, &log).map_err(|e| format!("tunnel of host {host}: {e}"))?;
        Ok(Tunnel { host: host.to_string(), child, log, endpoint: endpoint.to_string(), exited: false })
    }

    /// SIGTERM, then SIGKILL after `grace`.
    pub(crate) fn stop(&mut self, grace: Duration) {
        if matches!(self.child.try_wait(), Ok(None)) {
            let _ = self.child.terminate();
        }
        if !matches!(self.child.wait_timeout(grace), Ok(Some(_))) {
            let _ = self.child.kill();
        }
    }
}

/// The tunnels and held services of a run with a drive on another host.
/// Dropping it stops the tunnels (SIGTERM, then SIGKILL) and closes the held
/// services; the caller then removes the domains ([`Remote::remote_run`]).
pub struct Remote {
    pub corner: Corner,
    remote_run: RunId,
    tunnels: Vec<Tunnel>,
    held: Vec<Held>,
    /// The drive is on another machine: only the plant's side is here,
    /// listening on this endpoint.
    far: Option<String>,
}

/// The zenoh configuration of a tunnel: a peer, no multicast or gossip
/// scouting; `listen` or `connect` one endpoint.
fn zenoh_config(listen: Option<&str>, connect: Option<&str>) -> String {
    let list = |e: Option<&str>| e.map_or("[]".to_string(), |e| format!("[\"{e}\"]"));
    format!(
        "{{\n  mode: \"peer\",\n  listen: {{ endpoints: {} }},\n  connect: {{ endpoints: {} }},\n  scouting: {{ multicast: {{ enabled: false }}, gossip: {{ enabled: false }} }},\n}}\n",
        list(listen),
        list(connect)
    )
}

/// A free TCP port on 127.0.0.1 (bound, read, released: the listening
/// tunnel takes it a moment later).
fn free_loopback_port() -> std::io::Result<u16> {
    Ok(std::net::TcpListener::bind("127.0.0.1:0")?.local_addr()?.port())
}

/// Writes `<dir>/config/iceoryx2.toml`: the tunnel reads its iceoryx2
/// configuration from there (iceoryx2 0.10 src/config.rs:638-643, the
/// project-local config file relative to its working directory), and so
/// joins the domain of `run`.
fn write_iceoryx_config(dir: &Path, run: &RunId) -> Result<(), String> {
    let mut config = run.iox_config().map_err(|e| e.to_string())?;
    mirror_defaults(&mut config);
    let text = toml::to_string(&config).map_err(|e| format!("the iceoryx2 config of {}: {e}", dir.display()))?;
    let cfg = dir.join("config");
    std::fs::create_dir_all(&cfg).map_err(|e| format!("{}: {e}", cfg.display()))?;
    let file = cfg.join("iceoryx2.toml");
    std::fs::write(&file, text).map_err(|e| format!("{}: {e}", file.display()))
}

/// The defaults a tunnel creates a service it knows only from its peer
/// with (iceoryx2-link-tunnel 0.10 src/resolver.rs:87-92): at least what any
/// of the run's processes asks when it opens that service, so that a process
/// started after its tunnel can open what the tunnel created.
fn mirror_defaults(config: &mut iceoryx2::config::Config) {
    use savgs_shell::bus::{qos, EVENT_ID_MAX, MAX_BUFFER, MAX_NODES};
    let ps = [qos::PLANT_STATE, qos::DRIVE_STATE, qos::REFERENCE, qos::STATUS, qos::CONTROL, qos::HELLO];
    let p = &mut config.defaults.publish_subscribe;
    p.max_publishers = ps.iter().map(|q| q.max_publishers).max().unwrap_or(1);
    p.max_subscribers = ps.iter().map(|q| q.max_subscribers).max().unwrap_or(1);
    p.publisher_history_size = ps.iter().map(|q| q.history).max().unwrap_or(0);
    p.max_nodes = MAX_NODES;
    p.subscriber_max_buffer_size = MAX_BUFFER;
    p.subscriber_max_borrowed_samples = 2;
    p.enable_safe_overflow = true;
    let ev = [qos::WAKE, qos::INBOX, qos::STATUS_EVENT];
    let e = &mut config.defaults.event;
    e.max_notifiers = ev.iter().map(|q| q.max_notifiers).max().unwrap_or(1);
    e.max_listeners = ev.iter().map(|q| q.max_listeners).max().unwrap_or(1);
    e.max_nodes = MAX_NODES;
    e.event_id_max_value = EVENT_ID_MAX;
}

/// The probe's answer to `v`: the plant's side sends even values, the
/// drive's host answers each with the next odd one.
pub(crate) fn probe_answer(v: u64) -> Option<u64> {
    v.is_multiple_of(2).then_some(v + 1)
}

impl Remote {
    /// Opens the bridged services and starts the tunnels. On one machine:
    /// in both domains, the plant's side listening on a loopback port and
    /// the remote side connecting to it, then waits until a probe sample has
    /// gone through both ways, up to `startup_timeout_ms`. With the drive on
    /// another machine (`role.listen`): only the plant's side, listening on
    /// that endpoint; [`Remote::await_far_host`] then waits for the far side.
    pub fn start(spec: &CaseSpec, run: &RunId, role: &RemoteRole) -> Result<Remote, Error> {
        let corner = role.corner;
        let remote_run = run.on_host(host_of(corner)).map_err(|e| spec.err(e))?;
        let dir = spec.case_dir.join("tunnel");
        let proc_dir = spec.case_dir.join("processes");
        let mut remote = Remote { corner, remote_run: remote_run.clone(), tunnels: Vec::new(), held: Vec::new(), far: role.listen.clone() };
        let domains: Vec<&RunId> = if role.listen.is_some() { vec![run] } else { vec![run, &remote_run] };
        for r in &domains {
            remote.held.push(Held::open(r, corner).map_err(|e| spec.err(format!("tunnel: domain of host {}: {e}", r.host().unwrap_or("plant"))))?);
        }
        let endpoint = match &role.listen {
            Some(e) => e.clone(),
            None => format!("tcp/127.0.0.1:{}", free_loopback_port().map_err(|e| spec.err(format!("tunnel: no free loopback port: {e}")))?),
        };
        for (i, r) in domains.iter().enumerate() {
            let plant_side = i == 0;
            let host = if plant_side { "plant" } else { host_of(corner) };
            let t = Tunnel::start(&dir.join(host), &proc_dir, r, corner, plant_side, &endpoint).map_err(|e| spec.err(format!("tunnel: {e}")))?;
            remote.tunnels.push(t);
        }
        if remote.far.is_none() {
            remote.probe(spec, None)?;
        }
        Ok(remote)
    }

    /// The drive on another machine: prints the command to start its side
    /// with (`savgs remote-host`, the drive's arguments `drive_args`), and
    /// waits up to `startup_timeout_ms` until that side has answered the
    /// probe. Returns the command.
    pub fn await_far_host(&mut self, spec: &CaseSpec, bin_dir: &Path, drive_args: &[OsString]) -> Result<String, Error> {
        let Some(listen) = self.far.clone() else { return Ok(String::new()) };
        let command = far_command(&listen, self.corner, bin_dir, drive_args);
        let line = format!(
            "{command}  # savgs: case {} waits up to startup_timeout_ms = {} for drive {} on the far machine: run this there{}",
            spec.suspension.name(),
            savgs_config::num(spec.preset.sim.startup_timeout_s * 1e3),
            self.corner.name(),
            if command.contains(FAR_ADDRESS) {
                format!(" ({FAR_ADDRESS}: this machine's address on the network between them)")
            } else {
                String::new()
            }
        );
        if spec.progress.is_hidden() {
            eprintln!("{line}");
        } else {
            spec.progress.println(line);
        }
        self.probe(spec, Some(&command))?;
        Ok(command)
    }

    /// Round trips of the probe: the plant's side sends 2n, the remote side
    /// answers 2n + 1 once it has it ([`probe_answer`]; here on one machine,
    /// `savgs remote-host` on another, whose command is `far`); done when
    /// the answer is back.
    fn probe(&mut self, spec: &CaseSpec, far: Option<&str>) -> Result<(), Error> {
        let t0 = Instant::now();
        let timeout = Duration::from_secs_f64(spec.preset.sim.startup_timeout_s);
        let mut n = 0u64;
        let mut last_send = None::<Instant>;
        loop {
            if let Some(t) = self.tunnels.iter_mut().find_map(|t| (!matches!(t.child.try_wait(), Ok(None))).then_some(&*t)) {
                return Err(spec.err(format!("{} exited while starting: {} (its log: {})", t.describe(), t.tail(), t.log.display())));
            }
            if spec.stop.load(std::sync::atomic::Ordering::SeqCst) {
                return Err(spec.err("interrupted while waiting for the tunnel probe"));
            }
            if t0.elapsed() > timeout {
                let ms = savgs_config::num(timeout.as_secs_f64() * 1e3);
                if let Some(command) = far {
                    return Err(spec.err(format!(
                        "drive {} on the far machine did not answer the tunnel probe on {} within startup_timeout_ms = {ms}: start `{command}` there (and let TCP through to that port), or raise startup_timeout_ms ({}: {})",
                        self.corner.name(),
                        self.tunnels[0].endpoint,
                        self.tunnels[0].describe(),
                        self.tunnels[0].tail()
                    )));
                }
                let logs: Vec<String> = self.tunnels.iter().map(|t| format!("{}: {}", t.describe(), t.tail())).collect();
                return Err(spec.err(format!(
                    "the Zenoh link tunnels did not carry a probe sample both ways within startup_timeout_ms = {ms} ({})",
                    logs.join("; ")
                )));
            }
            let err = |e: String| spec.err(format!("tunnel probe: {e}"));
            let plant = &self.held[0];
            if last_send.is_none_or(|t| t.elapsed() > Duration::from_millis(100)) {
                n += 1;
                plant.send(2 * n).map_err(err)?;
                last_send = Some(Instant::now());
            }
            if let Some(remote) = self.held.get(1) {
                for v in remote.take().map_err(err)? {
                    if let Some(a) = probe_answer(v) {
                        remote.send(a).map_err(err)?;
                    }
                }
            }
            if plant.take().map_err(err)?.contains(&(2 * n + 1)) {
                return Ok(());
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// Whether the drive is on another machine (only the plant's tunnel here).
    pub fn is_far(&self) -> bool {
        self.far.is_some()
    }

    /// The endpoint the plant's tunnel listens on.
    pub fn endpoint(&self) -> &str {
        &self.tunnels[0].endpoint
    }

    /// The run as seen from the remote host's domain.
    pub fn remote_run(&self) -> &RunId {
        &self.remote_run
    }

    /// The host name the remote drive is started with (`--host`).
    pub fn host(&self) -> &'static str {
        host_of(self.corner)
    }

    /// A tunnel that exited since the last call: what to say of it.
    pub fn exited_tunnel(&mut self) -> Option<String> {
        for t in &mut self.tunnels {
            if t.exited {
                continue;
            }
            if let Ok(Some(status)) = t.child.try_wait() {
                t.exited = true;
                return Some(format!("{} exited with {status} (its log: {})", t.describe(), t.log.display()));
            }
        }
        None
    }

    /// Stops the tunnels: SIGTERM, then SIGKILL after `grace`.
    pub fn stop(&mut self, grace: Duration) {
        for t in &mut self.tunnels {
            if matches!(t.child.try_wait(), Ok(None)) {
                let _ = t.child.terminate();
            }
        }
        let t0 = Instant::now();
        for t in &mut self.tunnels {
            t.stop(grace.saturating_sub(t0.elapsed()));
        }
    }
}

impl Drop for Remote {
    fn drop(&mut self) {
        self.stop(Duration::from_secs(5));
        self.held.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zenoh_config_is_loopback_only() {
        let l = zenoh_config(Some("tcp/127.0.0.1:7447"), None);
        assert!(l.contains("listen: { endpoints: [\"tcp/127.0.0.1:7447\"] }"));
        assert!(l.contains("connect: { endpoints: [] }"));
        assert!(l.contains("multicast: { enabled: false }"));
        let c = zenoh_config(None, Some("tcp/127.0.0.1:7447"));
        assert!(c.contains("connect: { endpoints: [\"tcp/127.0.0.1:7447\"] }"));
    }

    #[test]
    fn remote_roles_with_and_without_an_endpoint() {
        assert_eq!(parse_remote("drive:FL"), Ok(RemoteRole { corner: Corner::FrontLeft, listen: None }));
        let r = parse_remote("drive:rr@tcp/10.1.2.1:7447").unwrap();
        assert_eq!((r.corner, r.listen.as_deref()), (Corner::RearRight, Some("tcp/10.1.2.1:7447")));
        assert!(parse_remote("drive:FL@tcp/10.1.2.1:0").unwrap_err().contains("fixed port"));
        assert!(parse_remote("drive:FL@10.1.2.1:7447").unwrap_err().contains("tcp/ADDRESS:PORT"));
        assert!(parse_remote("supervisor@tcp/10.1.2.1:7447").unwrap_err().contains("only a drive"));
        assert_eq!(parse_connect_endpoint("tcp/bench-a:7447").as_deref(), Ok("tcp/bench-a:7447"));
        assert!(parse_connect_endpoint("tcp/bench-a").is_err());
    }

    #[test]
    fn the_far_command_leaves_out_what_remote_host_sets() {
        let args: Vec<OsString> =
            ["--run-id", "r1", "--preset", "/p", "--case", "savgs", "--cpu", "1", "--corner", "FL", "--host", "FL", "--steps", "9"]
                .iter()
                .map(OsString::from)
                .collect();
        let c = far_command("tcp/10.1.2.1:7447", Corner::FrontLeft, Path::new("/b"), &args);
        assert_eq!(c, "/b/savgs remote-host --connect tcp/10.1.2.1:7447 --run-id r1 --corner FL -- --preset /p --case savgs --steps 9");
        // Listening on every interface: the far side needs this machine's address.
        let c = far_command("tcp/0.0.0.0:7447", Corner::FrontLeft, Path::new("/b"), &args);
        assert!(c.contains("--connect tcp/ADDRESS:7447"), "{c}");
    }

    #[test]
    fn bridged_services_are_the_runs_and_the_corners() {
        let run = RunId::new("r1").unwrap();
        let s = bridged_services(&run, Corner::FrontLeft);
        assert!(s.contains(&"savgs/r1/drive/FL/state".to_string()));
        assert!(!s.iter().any(|n| n.contains("/drive/FR/")));
        assert!(s.iter().all(|n| n.starts_with("savgs/r1/")));
    }
}
