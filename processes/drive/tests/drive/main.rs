//! Closed-loop tests of the drive library, one module per scenario.

mod common;
mod current_loop;
mod energy;
mod failsafe;
mod generating;
mod maps;
mod position;
mod power;
mod robust;
