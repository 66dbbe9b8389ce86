//! The full-vehicle plant: chassis, double-wishbone corners with the SAVGS
//! link as the strut's upper mount, tires, aero, powertrain, brakes and the
//! driver. A pure library: no I/O, no clock (`step(input) -> output`).
//!
//! | module        | what                                                        |
//! |---------------|-------------------------------------------------------------|
//! | [`geometry`]  | corner front-view kinematics, eqs. (8)-(20)                 |
//! | [`multibody`] | coordinates, mass matrix, generalized forces, energy rates  |
//! | [`tire`]      | Magic Formula, combined and transient slip                  |
//! | [`aero`]      | drag and downforce                                          |
//! | [`powertrain`]| engine envelope, differential, brakes                       |
//! | [`driver`]    | speed tracking with throttle and brake                      |
//! | [`plant`]     | the state machine: equilibrium, RK4 steps, outputs          |
//! | [`study`]     | the static link-length study of paper Fig. 7                |

pub mod aero;
pub mod driver;
pub mod dual;
pub mod error;
pub mod geometry;
pub mod io;
pub mod multibody;
pub mod plant;
pub mod powertrain;
pub mod study;
pub mod tire;

pub use error::PlantError;
pub use io::{CornerOutput, LinkDrive, PlantEnergy, PlantInput, PlantOutput};
pub use plant::Plant;
pub use study::{link_length_study, LinkCurve, LinkStudy, StudyPoint};
