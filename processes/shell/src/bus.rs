//! One iceoryx2 node per process and the run's services, opened with the
//! same quality of service by every process (iceoryx2 rejects an open whose
//! settings exceed the creator's, so they live here only).

use crate::run::RunId;
use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe};
use savgs_config::Corner;
use savgs_ipc_types::{ControlSample, DriveSample, Header, HelloSample, PlantSample, ReferenceSample, StatusSample};
use std::fmt::Debug;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// An iceoryx2 operation failed; `what` names the service or port.
#[derive(Debug, Clone, thiserror::Error)]
#[error("iceoryx2: {what}: {detail}")]
pub struct IpcError {
    pub what: String,
    pub detail: String,
}

impl IpcError {
    pub(crate) fn new(what: impl Into<String>, e: impl Debug) -> IpcError {
        IpcError { what: what.into(), detail: format!("{e:?}") }
    }
}

/// Largest number of samples a subscriber may buffer. The logger asks for
/// all of it, so that a logger that falls behind by up to a second at 1 kHz
/// loses nothing; the actors ask for [`ACTOR_BUFFER`].
pub const MAX_BUFFER: usize = 1024;
/// Subscriber buffer of the drives, the supervisor and the plant: they consume
/// every step, the slack only covers a stall.
pub const ACTOR_BUFFER: usize = 64;
/// History of the reference service: a drive (re)started mid-run gets the
/// references of the last steps (>= supervisor_delay_steps + 1, config max 100).
pub const REFERENCE_HISTORY: usize = 128;

/// Event ids on the wake and inbox services (declared with the samples, so
/// that the generated C header and Python module have them).
pub use savgs_ipc_types::event_id;

type PubSub<T> = publish_subscribe::PortFactory<ipc::Service, T, ()>;

/// Most nodes on one service (every process of a run, restarts, externals).
pub const MAX_NODES: usize = 32;
/// Highest event id on the run's event services.
pub const EVENT_ID_MAX: usize = 16;

/// The settings of one publish-subscribe service of the run. Every process
/// opens a service with the same settings, an external one too (the
/// orchestrator writes them into its join file); the rest is common:
/// [`MAX_NODES`], a subscriber buffer of up to [`MAX_BUFFER`], 2 borrowed
/// samples, safe overflow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PubSubQos {
    pub max_publishers: usize,
    pub max_subscribers: usize,
    pub history: usize,
}

/// The settings of one event service of the run ([`MAX_NODES`] and
/// [`EVENT_ID_MAX`] besides).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventQos {
    pub max_notifiers: usize,
    pub max_listeners: usize,
}

/// Each service's settings.
pub mod qos {
    use super::{EventQos, PubSubQos, REFERENCE_HISTORY};

    /// Plant samples: one publisher (the plant; two allow a restart to
    /// overlap the cleanup of the old one), drives, supervisor, logger,
    /// orchestrator and restarted drives as subscribers.
    /// A Zenoh link tunnel's bridge adds one more publisher.
    pub const PLANT_STATE: PubSubQos = PubSubQos { max_publishers: 3, max_subscribers: 16, history: 16 };
    /// One corner's drive samples: restarted incarnations add publishers.
    pub const DRIVE_STATE: PubSubQos = PubSubQos { max_publishers: 4, max_subscribers: 8, history: 4 };
    pub const REFERENCE: PubSubQos = PubSubQos { max_publishers: 4, max_subscribers: 16, history: REFERENCE_HISTORY };
    pub const STATUS: PubSubQos = PubSubQos { max_publishers: 24, max_subscribers: 4, history: 0 };
    /// Control samples keep a history, so that a drive restarted after Start
    /// sees it.
    pub const CONTROL: PubSubQos = PubSubQos { max_publishers: 2, max_subscribers: 24, history: 4 };
    /// Every process's hello, and the orchestrator's, which a process joining
    /// later reads from the history.
    pub const HELLO: PubSubQos = PubSubQos { max_publishers: 24, max_subscribers: 16, history: 1 };
    /// The plant, the orchestrator, the supervisor, a Zenoh link tunnel's
    /// bridge (docs/remote.md), and room for a restart to overlap.
    pub const WAKE: EventQos = EventQos { max_notifiers: 6, max_listeners: 24 };
    /// Listeners: the plant (the orchestrator for the status), and a Zenoh
    /// link tunnel's bridge and its wake-up listener.
    pub const INBOX: EventQos = EventQos { max_notifiers: 24, max_listeners: 4 };
    pub const STATUS_EVENT: EventQos = EventQos { max_notifiers: 24, max_listeners: 4 };
}

/// iceoryx2 warns on stderr that no config file exists when the run's
/// config is first made from its defaults (the defaults are what the run
/// uses): errors only, unless IOX2_LOG_LEVEL says otherwise.
fn quiet_iceoryx2() {
    set_log_level_from_env_or(LogLevel::Error);
}

/// A process's node on the run's services.
pub struct Bus {
    run: RunId,
    node: Node<ipc::Service>,
}

impl Bus {
    /// Creates the node `savgs/<run-id>/<who>`. iceoryx2's own signal
    /// handling is off: the shell's stop flag (ctrlc) handles SIGINT/SIGTERM.
    pub fn open(run: &RunId, who: &str) -> Result<Bus, IpcError> {
        quiet_iceoryx2();
        Bus::open_with(run, who, run.iox_config()?)
    }

    /// [`Bus::open`] for a process of `incarnation`. The first incarnation
    /// starts with the case, in the run's own domain, new and with no dead
    /// node in it: its node and each service it opens skip iceoryx2's scan
    /// of the domain for dead nodes (which reads every other node's files,
    /// once per service: with seven processes opening some ten services
    /// each, 25-30 ms of a case's start, BENCHMARKS.md "The exchange, third
    /// pass"). A restarted process (incarnation 2 on) keeps the scan: its
    /// dead predecessor's stale ports are what it removes.
    pub fn open_incarnation(run: &RunId, who: &str, incarnation: u32) -> Result<Bus, IpcError> {
        quiet_iceoryx2();
        let mut config = run.iox_config()?;
        if incarnation == 1 {
            config.global.service.cleanup_dead_nodes_on_open = false;
            config.global.node.cleanup_dead_nodes_on_creation = false;
        }
        Bus::open_with(run, who, config)
    }

    fn open_with(run: &RunId, who: &str, config: Config) -> Result<Bus, IpcError> {
        let name = run.node(who);
        let node_name = NodeName::new(&name).map_err(|e| IpcError::new(format!("node name {name}"), e))?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .config(&config)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()
            .map_err(|e| IpcError::new(format!("create node {name}"), e))?;
        Ok(Bus { run: run.clone(), node })
    }

    pub fn run(&self) -> &RunId {
        &self.run
    }

    pub fn node(&self) -> &Node<ipc::Service> {
        &self.node
    }

    fn service_name(name: &str) -> Result<ServiceName, IpcError> {
        ServiceName::new(name).map_err(|e| IpcError::new(format!("service name {name}"), e))
    }

    fn pubsub<T: Debug + ZeroCopySend>(&self, name: &str, qos: PubSubQos) -> Result<PubSub<T>, IpcError> {
        self.node
            .service_builder(&Self::service_name(name)?)
            .publish_subscribe::<T>()
            .max_publishers(qos.max_publishers)
            .max_subscribers(qos.max_subscribers)
            .max_nodes(MAX_NODES)
            .subscriber_max_buffer_size(MAX_BUFFER)
            .subscriber_max_borrowed_samples(2)
            .history_size(qos.history)
            .enable_safe_overflow(true)
            .open_or_create()
            .map_err(|e| IpcError::new(format!("open service {name}"), e))
    }

    fn event(&self, name: &str, qos: EventQos) -> Result<event::PortFactory<ipc::Service>, IpcError> {
        self.node
            .service_builder(&Self::service_name(name)?)
            .event()
            .max_notifiers(qos.max_notifiers)
            .max_listeners(qos.max_listeners)
            .max_nodes(MAX_NODES)
            .event_id_max_value(EVENT_ID_MAX)
            .open_or_create()
            .map_err(|e| IpcError::new(format!("open event service {name}"), e))
    }

    pub fn plant_state(&self) -> Result<PubSub<PlantSample>, IpcError> {
        self.pubsub(&self.run.plant_state(), qos::PLANT_STATE)
    }

    pub fn drive_state(&self, corner: Corner) -> Result<PubSub<DriveSample>, IpcError> {
        self.pubsub(&self.run.drive_state(corner), qos::DRIVE_STATE)
    }

    pub fn reference(&self) -> Result<PubSub<ReferenceSample>, IpcError> {
        self.pubsub(&self.run.reference(), qos::REFERENCE)
    }

    pub fn status(&self) -> Result<PubSub<StatusSample>, IpcError> {
        self.pubsub(&self.run.status(), qos::STATUS)
    }

    pub fn control(&self) -> Result<PubSub<ControlSample>, IpcError> {
        self.pubsub(&self.run.control(), qos::CONTROL)
    }

    pub fn hello(&self) -> Result<PubSub<HelloSample>, IpcError> {
        self.pubsub(&self.run.hello(), qos::HELLO)
    }

    pub fn wake(&self) -> Result<event::PortFactory<ipc::Service>, IpcError> {
        self.event(&self.run.wake(), qos::WAKE)
    }

    pub fn inbox(&self) -> Result<event::PortFactory<ipc::Service>, IpcError> {
        self.event(&self.run.inbox(), qos::INBOX)
    }

    pub fn status_event(&self) -> Result<event::PortFactory<ipc::Service>, IpcError> {
        self.event(&self.run.status(), qos::STATUS_EVENT)
    }

    /// A typed publisher on `factory`.
    pub fn publisher<T: Debug + ZeroCopySend + Copy + HasHeader>(&self, factory: &PubSub<T>, what: &str) -> Result<Tx<T>, IpcError> {
        let port = factory.publisher_builder().create().map_err(|e| IpcError::new(format!("publisher {what}"), e))?;
        Ok(Tx { port, what: what.to_string() })
    }

    /// The hello publisher (see [`HelloTx`]).
    pub fn hello_publisher(&self) -> Result<HelloTx, IpcError> {
        let port = self.hello()?.publisher_builder().create().map_err(|e| IpcError::new("publisher hello", e))?;
        Ok(HelloTx { port })
    }

    /// A typed subscriber on `factory` buffering `buffer` samples.
    pub fn subscriber<T: Debug + ZeroCopySend + Copy>(&self, factory: &PubSub<T>, buffer: usize, what: &str) -> Result<Rx<T>, IpcError> {
        let port = factory.subscriber_builder().buffer_size(buffer).create().map_err(|e| IpcError::new(format!("subscriber {what}"), e))?;
        Ok(Rx { port, what: what.to_string() })
    }

    pub fn notifier(&self, factory: &event::PortFactory<ipc::Service>, what: &str) -> Result<Wake, IpcError> {
        let port = factory.notifier_builder().create().map_err(|e| IpcError::new(format!("notifier {what}"), e))?;
        Ok(Wake { port, what: what.to_string() })
    }

    pub fn listener(&self, factory: &event::PortFactory<ipc::Service>, what: &str) -> Result<WaitFor, IpcError> {
        let port = factory.listener_builder().create().map_err(|e| IpcError::new(format!("listener {what}"), e))?;
        Ok(WaitFor { port, what: what.to_string() })
    }
}

/// Samples whose header the shell stamps.
pub trait HasHeader {
    fn header_mut(&mut self) -> &mut Header;
    fn header(&self) -> &Header;
}

macro_rules! has_header {
    ($($t:ty),*) => {$(
        impl HasHeader for $t {
            fn header_mut(&mut self) -> &mut Header { &mut self.header }
            fn header(&self) -> &Header { &self.header }
        }
    )*};
}
has_header!(PlantSample, DriveSample, ReferenceSample, StatusSample, ControlSample);

/// Wall-clock time [ns since the Unix epoch] for `Header::send_time_ns`.
pub fn wall_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_nanos() as u64).unwrap_or(0)
}

/// A publisher that stamps the send time.
pub struct Tx<T: Debug + ZeroCopySend + 'static> {
    port: Publisher<ipc::Service, T, ()>,
    what: String,
}

impl<T: Debug + ZeroCopySend + Copy + HasHeader> Tx<T> {
    /// Copies `sample` into shared memory with `send_time_ns` stamped now.
    pub fn send(&self, sample: &T) -> Result<(), IpcError> {
        let mut s = *sample;
        s.header_mut().send_time_ns = wall_ns();
        let loan = self.port.loan_uninit().map_err(|e| IpcError::new(format!("loan {}", self.what), e))?;
        loan.write_payload(s).send().map_err(|e| IpcError::new(format!("send {}", self.what), e))?;
        Ok(())
    }

    /// Connects subscribers that appeared since the last send and delivers
    /// the history to them (iceoryx2 does this only on a send otherwise).
    pub fn update_connections(&self) -> Result<(), IpcError> {
        use iceoryx2::port::update_connections::UpdateConnections;
        self.port.update_connections().map_err(|e| IpcError::new(format!("connect {}", self.what), e))
    }
}

/// The publisher of a process's hello: kept open for the life of the
/// process, since a subscriber cannot read a sample whose publisher is gone.
pub struct HelloTx {
    port: Publisher<ipc::Service, HelloSample, ()>,
}

impl HelloTx {
    pub fn send(&self, hello: &HelloSample) -> Result<(), IpcError> {
        let loan = self.port.loan_uninit().map_err(|e| IpcError::new("loan hello", e))?;
        loan.write_payload(*hello).send().map_err(|e| IpcError::new("send hello", e))?;
        Ok(())
    }

    /// Delivers the hello (the history) to subscribers that appeared since.
    pub fn update_connections(&self) -> Result<(), IpcError> {
        use iceoryx2::port::update_connections::UpdateConnections;
        self.port.update_connections().map_err(|e| IpcError::new("connect hello", e))
    }
}

/// A subscriber that copies samples out (they are small, and a copy frees the
/// shared-memory slot at once).
pub struct Rx<T: Debug + ZeroCopySend + 'static> {
    port: Subscriber<ipc::Service, T, ()>,
    what: String,
}

impl<T: Debug + ZeroCopySend + Copy> Rx<T> {
    pub fn try_recv(&self) -> Result<Option<T>, IpcError> {
        match self.port.receive() {
            Ok(Some(s)) => Ok(Some(*s.payload())),
            Ok(None) => Ok(None),
            Err(e) => Err(IpcError::new(format!("receive {}", self.what), e)),
        }
    }

    /// True if a sample is waiting (connects to new publishers first).
    pub fn has_samples(&self) -> Result<bool, IpcError> {
        self.port.has_samples().map_err(|e| IpcError::new(format!("receive {}", self.what), e))
    }

    /// Calls `f` for every sample in the buffer, oldest first.
    pub fn drain(&self, mut f: impl FnMut(T)) -> Result<usize, IpcError> {
        let mut n = 0;
        while let Some(s) = self.try_recv()? {
            f(s);
            n += 1;
        }
        Ok(n)
    }
}

/// An event notifier.
pub struct Wake {
    port: Notifier<ipc::Service>,
    what: String,
}

impl Wake {
    pub fn notify(&self, id: usize) -> Result<(), IpcError> {
        self.port.notify_with_custom_event_id(EventId::new(id)).map(|_| ()).map_err(|e| IpcError::new(format!("notify {}", self.what), e))
    }
}

/// An event listener.
pub struct WaitFor {
    port: Listener<ipc::Service>,
    what: String,
}

impl WaitFor {
    /// Blocks until a notification or `timeout`; true if woken by an event.
    /// Every pending notification is consumed.
    pub fn wait(&self, timeout: Duration) -> Result<bool, IpcError> {
        match self.port.timed_wait(|_| {}, timeout) {
            Ok(n) => Ok(n > 0),
            // A signal (SIGTERM, SIGINT) ends the wait; the caller checks the stop flag.
            Err(ListenerWaitError::InterruptSignal) => Ok(false),
            Err(e) => Err(IpcError::new(format!("wait {}", self.what), e)),
        }
    }

    /// Consumes pending notifications without blocking.
    pub fn clear(&self) -> Result<(), IpcError> {
        self.port.try_wait(|_| {}).map(|_| ()).map_err(|e| IpcError::new(format!("wait {}", self.what), e))
    }
}
