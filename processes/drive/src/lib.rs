//! One SAVGS actuator unit: bridge, PMSM electrical dynamics with iron loss,
//! gearbox, the position loop B, the current loops C1/C2 and every limit of
//! paper Fig. 11. A pure library: no I/O, no clock.
//!
//! | file           | what                                              |
//! |----------------|---------------------------------------------------|
//! | `drive.rs`     | [`Drive`]: one actuator period, multi-rate        |
//! | `pmsm.rs`      | PMSM dq0 with iron loss, eqs. (2)-(5)             |
//! | `gearbox.rs`   | eqs. (6)-(7)                                      |
//! | `bridge.rs`    | eqs. (24)-(25), bridge loss                       |
//! | `limits.rs`    | Sat B1/B2 (22), blend with a_x, g(M, w) (23)      |
//! | `pid.rs`       | B, C1, C2 with conditional integration            |
//! | `reference.rs` | Sat A, bumpless ramps, fail-safe ramp to 0        |
//! | `energy.rs`    | the energy books                                  |
//! | `maps.rs`      | steady-state actuator maps (Fig. 9)               |

pub mod bridge;
pub mod drive;
pub mod energy;
pub mod gearbox;
pub mod io;
pub mod limits;
pub mod maps;
pub mod pid;
pub mod pmsm;
pub mod reference;

pub use drive::{Drive, DriveError, SubstepSample, MAX_SUBSTEPS};
pub use io::{DriveEnergy, DriveInput, DriveOutput, LimitFlags};
pub use maps::{actuator_maps, ActuatorMaps};
