//! Integration tests of the logger library: one binary, one module per scenario.

mod common;

mod compare;
mod errors;
mod gaps;
mod kill_restart;
mod python;
mod round_trip;
