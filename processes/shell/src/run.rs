//! Run ids and the names of a run's iceoryx2 services and nodes.

use crate::bus::IpcError;
use iceoryx2::prelude::{Config, FileName, Path as IoxPath, SemanticString};
use savgs_config::Corner;
use savgs_ipc_types::service;
use std::fmt;
use std::path::{Path, PathBuf};

/// The iceoryx2 configuration of the run domain `tag` (see [`RunId::iox_config`]).
pub fn domain_config(tag: &str) -> Result<Config, IpcError> {
    let mut c = Config::global_config().clone();
    c.global.prefix = FileName::new(domain_shm_prefix(tag).as_bytes()).map_err(|e| IpcError::new("iceoryx2 prefix", e))?;
    let root = format!("{}/", domain_root(tag).display());
    c.global.set_root_path(&IoxPath::new(root.as_bytes()).map_err(|e| IpcError::new(format!("iceoryx2 root {root}"), e))?);
    Ok(c)
}

/// `sv<tag>_`.
pub fn domain_shm_prefix(tag: &str) -> String {
    format!("sv{tag}_")
}

/// Where the run domains' root directories are: /dev/shm, a tmpfs, so that
/// the files iceoryx2 creates, locks and removes for every node, service and
/// port stay in memory. On the disk (/tmp on this project's machines) a
/// case's seven processes took some 25 ms longer to start (BENCHMARKS.md,
/// "The exchange, second pass").
pub const DOMAIN_ROOT_PARENT: &str = "/dev/shm";

/// `/dev/shm/savgs-<tag>`.
pub fn domain_root(tag: &str) -> PathBuf {
    Path::new(DOMAIN_ROOT_PARENT).join(format!("savgs-{tag}"))
}

/// Whether `s` is a domain tag: 12 lower-case hex digits.
pub fn is_domain_tag(s: &str) -> bool {
    s.len() == 12 && s.bytes().all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
}

/// The domain tag of a /dev/shm file of a run domain (`sv<tag>_...`).
pub fn shm_domain_tag(file_name: &str) -> Option<&str> {
    file_name.strip_prefix("sv").and_then(|r| r.split_once('_')).map(|(t, _)| t).filter(|t| is_domain_tag(t))
}

/// The domain tag of a run domain's root directory name in
/// [`DOMAIN_ROOT_PARENT`] (`savgs-<tag>`).
pub fn root_domain_tag(dir_name: &str) -> Option<&str> {
    dir_name.strip_prefix("savgs-").filter(|t| is_domain_tag(t))
}

/// Longest accepted run id (service names stay well inside iceoryx2's limit).
pub const RUN_ID_MAX_LEN: usize = 64;

/// Every service and node name of the run starts with `savgs/<run-id>/`, so
/// that runs in parallel never meet and a run's resources can be found.
///
/// A run may span several iceoryx2 domains, one per host: the processes on
/// another host name it with [`RunId::on_host`], and the Zenoh link tunnel
/// bridges the domains (docs/remote.md).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RunId(String, Option<String>);

/// Why a string is not a run id.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RunIdError {
    /// The run id is empty.
    #[error("run id is empty")]
    Empty,
    /// The run id is longer than [`RUN_ID_MAX_LEN`].
    #[error("run id `{0}` is longer than {RUN_ID_MAX_LEN} characters")]
    TooLong(String),
    /// The run id has a character other than ASCII letters, digits, '-', '_'.
    #[error("run id `{id}` has the character {ch:?}: only ASCII letters, digits, '-' and '_' are allowed")]
    BadChar { id: String, ch: char },
}

impl RunId {
    pub fn new(id: &str) -> Result<RunId, RunIdError> {
        if id.is_empty() {
            return Err(RunIdError::Empty);
        }
        if id.len() > RUN_ID_MAX_LEN {
            return Err(RunIdError::TooLong(id.to_string()));
        }
        if let Some(ch) = id.chars().find(|c| !(c.is_ascii_alphanumeric() || *c == '-' || *c == '_')) {
            return Err(RunIdError::BadChar { id: id.to_string(), ch });
        }
        Ok(RunId(id.to_string(), None))
    }

    /// The same run in the iceoryx2 domain of host `host` (the services keep
    /// their names; only the domain differs). `host` is validated like a run id.
    pub fn on_host(&self, host: &str) -> Result<RunId, RunIdError> {
        RunId::new(host)?;
        Ok(RunId(self.0.clone(), Some(host.to_string())))
    }

    /// The host whose domain this is; None for the run's own (the plant's).
    pub fn host(&self) -> Option<&str> {
        self.1.as_deref()
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The run's own iceoryx2 domain. Every shared-memory file of the run is
    /// named `sv<tag>_...` in /dev/shm ([`RunId::shm_prefix`]), and its node
    /// and service directories live under `/dev/shm/savgs-<tag>/`
    /// ([`RunId::iox_root`]), `<tag>` being [`RunId::domain_tag`]: nothing goes to iceoryx2's shared default
    /// (/tmp/iceoryx2, `iox2_` files), runs in parallel share nothing, not
    /// even iceoryx2's per-domain node counter, and once the run's processes
    /// are gone [`crate::cleanup_run`] can remove all of it. Every process of
    /// the run derives the same domain from the run id it is given.
    pub fn iox_config(&self) -> Result<Config, IpcError> {
        domain_config(&self.domain_tag()).map_err(|e| IpcError { what: format!("run {}: {}", self.0, e.what), detail: e.detail })
    }

    /// 12 hex digits of a 64-bit FNV-1a hash of the run id: short, because
    /// iceoryx2's event sockets live under the root directory and a Unix
    /// socket path may not exceed 107 bytes (the whole run id in both the
    /// root and the prefix made them too long).
    /// The domain of another host hashes `<run-id>@<host>`.
    pub fn domain_tag(&self) -> String {
        let key = match &self.1 {
            None => self.0.clone(),
            Some(host) => format!("{}@{host}", self.0),
        };
        let h = key.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3));
        format!("{:012x}", h >> 16)
    }

    /// `sv<tag>_`: the start of the name of every file of the run in /dev/shm.
    pub fn shm_prefix(&self) -> String {
        domain_shm_prefix(&self.domain_tag())
    }

    /// `/dev/shm/savgs-<tag>`: the run's iceoryx2 root directory.
    pub fn iox_root(&self) -> PathBuf {
        domain_root(&self.domain_tag())
    }

    /// `savgs/<run-id>/`: the prefix of every service and node of the run.
    pub fn prefix(&self) -> String {
        format!("savgs/{}/", self.0)
    }

    /// Pub-sub of [`savgs_ipc_types::PlantSample`]: `savgs/<run-id>/plant/state`.
    pub fn plant_state(&self) -> String {
        service::fill(service::PLANT_STATE, &self.0, "")
    }

    /// Pub-sub of [`savgs_ipc_types::DriveSample`]: `savgs/<run-id>/drive/FL/state` ...
    pub fn drive_state(&self, corner: Corner) -> String {
        service::fill(service::DRIVE_STATE, &self.0, corner.name())
    }

    /// Pub-sub of [`savgs_ipc_types::ReferenceSample`]: `savgs/<run-id>/supervisor/reference`.
    pub fn reference(&self) -> String {
        service::fill(service::REFERENCE, &self.0, "")
    }

    /// Pub-sub of [`savgs_ipc_types::StatusSample`] (every process -> orchestrator),
    /// and the event service of the same name that signals a new status.
    pub fn status(&self) -> String {
        service::fill(service::STATUS, &self.0, "")
    }

    /// Pub-sub of [`savgs_ipc_types::ControlSample`] (orchestrator -> every process).
    pub fn control(&self) -> String {
        service::fill(service::CONTROL, &self.0, "")
    }

    /// Event: the plant (and the orchestrator, after a control sample) wakes
    /// the drives and the supervisor: `savgs/<run-id>/plant/wake`.
    pub fn wake(&self) -> String {
        service::fill(service::WAKE, &self.0, "")
    }

    /// Event: the drives, the supervisor (and the orchestrator) wake the
    /// plant: `savgs/<run-id>/plant/inbox`.
    pub fn inbox(&self) -> String {
        service::fill(service::INBOX, &self.0, "")
    }

    /// Pub-sub of [`savgs_ipc_types::HelloSample`], the handshake: `savgs/<run-id>/hello`.
    pub fn hello(&self) -> String {
        service::fill(service::HELLO, &self.0, "")
    }

    /// Node name of a process of the run: `savgs/<run-id>/<who>`.
    pub fn node(&self, who: &str) -> String {
        service::fill(service::NODE, &self.0, who)
    }
}

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::str::FromStr for RunId {
    type Err = RunIdError;
    fn from_str(s: &str) -> Result<RunId, RunIdError> {
        RunId::new(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validates() {
        assert!(RunId::new("run-1_A").is_ok());
        assert_eq!(RunId::new(""), Err(RunIdError::Empty));
        assert!(matches!(RunId::new("a/b"), Err(RunIdError::BadChar { ch: '/', .. })));
        assert!(matches!(RunId::new("a b"), Err(RunIdError::BadChar { ch: ' ', .. })));
        assert!(matches!(RunId::new("é"), Err(RunIdError::BadChar { .. })));
        assert!(RunId::new(&"x".repeat(RUN_ID_MAX_LEN)).is_ok());
        assert!(matches!(RunId::new(&"x".repeat(RUN_ID_MAX_LEN + 1)), Err(RunIdError::TooLong(_))));
    }

    #[test]
    fn names() {
        let r = RunId::new("r1").unwrap();
        assert_eq!(r.plant_state(), "savgs/r1/plant/state");
        assert_eq!(r.drive_state(Corner::RearLeft), "savgs/r1/drive/RL/state");
        assert_eq!(r.reference(), "savgs/r1/supervisor/reference");
        assert_eq!(r.status(), "savgs/r1/status");
        assert_eq!(r.control(), "savgs/r1/control");
        assert_eq!(r.wake(), "savgs/r1/plant/wake");
        assert_eq!(r.inbox(), "savgs/r1/plant/inbox");
        assert!(r.node("drive-FL").starts_with(&r.prefix()));
    }

    #[test]
    fn another_host_has_its_own_domain_and_the_same_names() {
        let r = RunId::new("r1").unwrap();
        let fl = r.on_host("FL").unwrap();
        assert_ne!(r.domain_tag(), fl.domain_tag());
        assert_ne!(fl.domain_tag(), r.on_host("FR").unwrap().domain_tag());
        assert!(is_domain_tag(&fl.domain_tag()));
        assert_eq!(fl.plant_state(), r.plant_state());
        assert_eq!(fl.host(), Some("FL"));
        assert!(r.on_host("a/b").is_err());
    }
}
