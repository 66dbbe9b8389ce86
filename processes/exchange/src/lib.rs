//! The rules of the SAVGS exchange, sans I/O (the quinn-proto way): state
//! machines fed what a process saw (samples, statuses, the orchestrator's
//! news of dead processes, the time on the caller's clock) that decide
//! every simulated value the exchange affects: whose answer counts, when a
//! source is lost and how it comes back (incarnations), the real-time
//! watchdog, how each link is driven, which reference a drive gets, and
//! the lock-step back-pressure on the logger.
//!
//! Two drivers run them: the iceoryx2 process loops of savgs-shell (each
//! a thin adapter: receive, feed, act) and the in-process runner of the
//! orchestrator, which feeds them the actor libraries' outputs directly.
//! So lock-step's bit-identity with in-process rests on shared code, faults
//! in simulated time included. This crate reaches no IPC crate, no clock
//! and no I/O (tests/tests/purity.rs).
//!
//! - [`plant`]: [`PlantExchange`], the plant's side, with [`AnswerWait`]
//!   (the lock-step deadlines, stalls excluded).
//! - [`follower`]: [`FollowerQueue`], which plant sample a drive or the
//!   supervisor answers next.
//! - [`schedule`]: faults in simulated time, the initial links, the
//!   reference line and [`drive_reference`].

pub mod follower;
pub mod plant;
pub mod schedule;

pub use follower::{FollowerQueue, Received};
pub use plant::{
    late_answer_grace, slot_of, AnswerWait, Gate, Gone, Hold, Nanos, PlantExchange, PlantRules, Publish, Source, Timing, LOG_WINDOW, SUPERVISOR,
};
pub use schedule::{drive_reference, initial_links, ReferenceChoice, ReferenceLine, SimFault, REFERENCE_RING};
