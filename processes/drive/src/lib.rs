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

//!
//! ## Rates and integrator
//! Loop B, Sat B1/B2 and g(M, w) run once per actuator period (1 kHz); C1,
//! C2 and the electrical model run `current_loop_rate_khz` (40 kHz, 40
//! substeps): C1's sampled pole 1 - h Kp V_max / L is +0.35 there, -0.31
//! at 20 kHz (tests/drive/current_loop.rs). The electrical states advance by
//! the implicit midpoint rule (A-stable, second order, and exact for the
//! quadratic magnetic energy), with every power taken at the midpoint, so
//! the energy books close to rounding.
//!
//! ## Choices beyond the paper (each documented where it is made)
//! - K_e blends with the electromagnetic power mode, K_t + K_s max(0, M),
//!   so it does not jump and the stray loss is never negative (pmsm.rs).
//! - B's derivative acts on the measured link speed (no kick on steps).
//! - Speed-voltage decoupling feedforward in C1/C2, so the standstill
//!   stability check holds at speed; a current-limit guard with C1's gains
//!   holds the q current at Sat B1/B2 despite C2's low gain (drive.rs).
//! - g(M, w) acts after Sat B1/B2 as in Fig. 11, is bounded again by them,
//!   uses the speed extrapolated to the period's end, and its gain is the
//!   pole-matched per-period equivalent of K_w = 2 (limits.rs).
//! - The power term of (25) applies only while the bridge draws power
//!   (bridge.rs); regeneration is bounded by Sat B1/B2.
//! - Sat B1/B2 blend from continuous to peak with |a_x| by a normalised
//!   arctangent that is exactly continuous at a_x = 0 and exactly peak from
//!   `limit_blend_full_mps2` (limits.rs, actuator.toml).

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
pub use io::{limit, DriveEnergy, DriveInput, DriveOutput, DrivePeriod, LimitFlags};
pub use maps::{actuator_maps, ActuatorMaps};
