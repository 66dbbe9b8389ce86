//! The full-vehicle plant: chassis, double-wishbone corners with the SAVGS
//! link as the strut's upper mount, tires, aero, powertrain, brakes and the
//! driver. A pure library: no I/O, no clock (`step(input) -> output`).
//!
//! Model choices (parameters and their sources: `config/presets/*/vehicle.toml`):
//! - 18 generalized coordinates ([`multibody`]): chassis x, y, z, roll,
//!   pitch, yaw; per corner the lower wishbone angle th_LW, the link
//!   rotation theta and the wheel spin. Steering is a kinematic constraint
//!   (wheels straight ahead, no steering DOF, so no steering energy terms).
//! - Corners: front-view four-bar A-B-D-C from the preset's hardpoints, the
//!   strut from E (lower wishbone) to F (link end), eqs. (8)-(20) exactly.
//!   Side view: the wheel centre moves on a straight path of slope
//!   tan(side_view_angle) (inclined pivot axes): 20 % anti-dive front, 30 %
//!   anti-squat (and anti-lift) rear with the preset.
//! - Static equilibrium by Newton's method on the equations of motion
//!   (zero accelerations, the drive balancing drag at the start speed);
//!   the strut preloads come from eq. (18) at the design ride height.
//! - Tires: Magic Formula with load sensitivity, cosine combined-slip
//!   weighting, first-order transient slip (relaxation lengths) and
//!   low-speed contact damping; radial spring-damper without tension.
//! - Powertrain: carrier torque envelope min(T_max i_1 i_f, P_max / w) eta,
//!   constant reflected inertia, open differential with viscous coupling.
//!   Brakes: front/rear split, smoothed at zero wheel speed, anti-lock fade.
//! - Driver: feedforward + PI on speed at the actuator rate.
//! - Integrator: RK4, `plant_substeps` steps per actuator period, with the
//!   stiff dissipative terms (brakes near their fade band, the tire's
//!   low-speed contact damping) implicit in a Strang splitting, and
//!   `plant_substeps_low_speed` explicit steps while the car moves through
//!   the low-speed regime (docs/model.md, "The integrator"); every energy
//!   term of [`PlantEnergy`] is a state of the integrator or booked exactly
//!   by the implicit sub-steps.
//! - `LinkDrive::Locked` freezes the link where it is (at rotation 0 in a
//!   passive run); a link that is moving when it is locked loses its kinetic
//!   energy, booked as `link_lock_out_j`. There is no end stop: a torque above
//!   the strut's holding torque (about 95 N m front and 90 N m rear at rest,
//!   more under load transfer) turns the link past 180 deg.
//! - Ground clearance: chassis points on the centreline 1000 mm ahead of the
//!   front axle (splitter lip) and 800 mm behind the rear axle (diffuser
//!   exit), and below each axle; heave is measured from the design static
//!   equilibrium at rest.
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
pub mod safe_state;
pub mod study;
pub mod tire;

pub use error::PlantError;
pub use io::{ChassisState, CornerOutput, LinkDrive, PlantEnergy, PlantInput, PlantOutput};
pub use plant::Plant;
pub use study::{link_length_study, LinkCurve, LinkStudy, StudyPoint};
