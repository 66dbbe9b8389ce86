//! The conversions between the actor libraries' port structs and the
//! samples, compiled once: the process binaries, the orchestrator's
//! in-process runner and the tests all call these, so that a lock-step run
//! and an in-process run compute the same samples from the same outputs.
//!
//! The struct patterns name every field without `..`: a field added to a
//! port struct fails to compile here until the sample carries it too.

pub mod drive;
pub mod plant;
pub mod supervisor;
