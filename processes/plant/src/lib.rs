//! The full-vehicle plant: chassis, double-wishbone corners with the SAVGS
//! link as the strut's upper mount, tires, aero, powertrain, brakes and the
//! driver. A pure library: no I/O, no clock (`step(input) -> output`).

pub mod io;

pub use io::{CornerOutput, LinkDrive, PlantEnergy, PlantInput, PlantOutput};
