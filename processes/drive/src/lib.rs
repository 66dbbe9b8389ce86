//! One SAVGS actuator unit: bridge, PMSM electrical dynamics with iron loss,
//! gearbox, the position loop B, the current loops C1/C2 and every limit of
//! paper Fig. 11. A pure library: no I/O, no clock.

pub mod io;

pub use io::{DriveEnergy, DriveInput, DriveOutput, LimitFlags};
