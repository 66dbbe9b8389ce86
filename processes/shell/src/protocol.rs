//! The pieces of the exchange that decide simulated values, shared by the
//! process loops and the in-process runner so that both compute the same
//! numbers: how a link is driven, which reference a drive uses for a step,
//! and the actor interfaces the loops drive (with their benchmark-only null
//! models). A link command is the plant's own [`LinkDrive`]; it becomes the
//! sample's `link_drive` code only where the sample is written
//! ([`crate::convert::plant::link_code`]).

use crate::convert::plant::link_code;
/// The schedule and the reference line are the exchange core's
/// (savgs-exchange), shared with the in-process runner.
pub use savgs_exchange::{initial_links, ReferenceLine, SimFault, REFERENCE_RING};
use savgs_ipc_types::{DrivePeriod, DriveSample, PlantSample, ReferenceSample};
use savgs_plant::LinkDrive;

/// Fills what the exchange adds to a plant sample: the header's sender and
/// incarnation, how each link was driven during the period that led to the
/// sample (with the incarnation of the drive applied, 0 for none), and
/// whether the drives may use the reference of step `step - d`.
pub fn finish_plant_sample(s: &mut PlantSample, incarnation: u32, links: &[LinkDrive; 4], drive_incarnation: &[u32; 4], reference_valid: bool) {
    s.header.protocol_version = savgs_ipc_types::PROTOCOL_VERSION;
    s.header.sender = savgs_ipc_types::SenderId::Plant as u32;
    s.header.incarnation = incarnation;
    for (c, link) in links.iter().enumerate() {
        (s.link_drive[c], s.link_torque_nm[c]) = link_code(*link);
    }
    s.drive_incarnation = *drive_incarnation;
    s.reference_valid = reference_valid as u32;
}

/// Fills what the exchange adds to a drive sample: the header (the plant
/// sample's step and time), the corner, and the reference it was given.
pub fn finish_drive_sample(s: &mut DriveSample, plant: &PlantSample, corner: usize, incarnation: u32, reference: Option<f64>) {
    s.header = savgs_ipc_types::Header::new(
        savgs_ipc_types::SenderId::drive(corner).expect("corner index 0..4"),
        incarnation,
        plant.header.step,
        plant.header.sim_time_s,
    );
    s.corner = corner as u32;
    s.reference_valid = reference.is_some() as u32;
    s.reference_in_rad = reference.unwrap_or(0.0);
}

/// Fills the header of a reference sample: the plant sample's step and time.
pub fn finish_reference_sample(s: &mut ReferenceSample, plant: &PlantSample, incarnation: u32) {
    s.header = savgs_ipc_types::Header::new(savgs_ipc_types::SenderId::Supervisor, incarnation, plant.header.step, plant.header.sim_time_s);
}

/// The plant as the shell's loop drives it. [`crate::convert::plant`] implements it
/// for `savgs_plant::Plant`; [`NullPlant`] is the benchmark floor.
pub trait PlantModel {
    /// The state at step 0, before any period (header: step and time only).
    fn initial(&mut self) -> PlantSample;
    /// One actuator period with `links`; the state at the next step.
    fn step(&mut self, links: &[LinkDrive; 4]) -> Result<PlantSample, String>;
}

/// One drive as the shell's loop drives it. The sample's header step and time
/// are set by the shell from the plant sample.
pub trait DriveModel {
    fn step(&mut self, plant: &PlantSample, reference: Option<f64>) -> Result<DriveSample, String>;
}

/// The supervisor as the shell's loop drives it.
pub trait SupervisorModel {
    fn step(&mut self, plant: &PlantSample) -> ReferenceSample;
}

/// BENCHMARK ONLY (`--null-model`): no physics. Each step copies the torques
/// it was given into the link angles of the next sample, so that the samples,
/// events and waits are those of a real run and the exchanged values can be
/// checked by a test.
#[derive(Debug, Clone)]
pub struct NullPlant {
    step: u64,
    dt_s: f64,
}

impl NullPlant {
    pub fn new(dt_s: f64) -> NullPlant {
        NullPlant { step: 0, dt_s }
    }
}

impl PlantModel for NullPlant {
    fn initial(&mut self) -> PlantSample {
        let mut s = PlantSample::default();
        s.header.step = 0;
        s
    }

    fn step(&mut self, links: &[LinkDrive; 4]) -> Result<PlantSample, String> {
        self.step += 1;
        let mut s = PlantSample::default();
        s.header.step = self.step;
        s.header.sim_time_s = self.step as f64 * self.dt_s;
        for (c, l) in links.iter().enumerate() {
            s.link_angle_rad[c] = link_code(*l).1;
        }
        Ok(s)
    }
}

/// BENCHMARK ONLY (`--null-model`): no motor, no loops. The torque is
/// `step + corner / 4` of the plant sample it answers (so a test can check
/// the plant applied the right step's sample); the reference is copied through.
#[derive(Debug, Clone)]
pub struct NullDrive {
    pub corner: usize,
}

impl NullDrive {
    /// The torque the null drive answers plant step `step` with.
    pub fn torque(step: u64, corner: usize) -> f64 {
        step as f64 + corner as f64 * 0.25
    }
}

impl DriveModel for NullDrive {
    fn step(&mut self, plant: &PlantSample, reference: Option<f64>) -> Result<DriveSample, String> {
        let period = DrivePeriod {
            link_torque_nm: NullDrive::torque(plant.header.step, self.corner),
            reference_used_rad: reference.unwrap_or(0.0),
            ..DrivePeriod::default()
        };
        Ok(DriveSample { period, ..DriveSample::default() })
    }
}

/// BENCHMARK ONLY (`--null-model`): the reference is `10 * step + corner`.
#[derive(Debug, Clone, Default)]
pub struct NullSupervisor;

impl NullSupervisor {
    pub fn reference(step: u64, corner: usize) -> f64 {
        10.0 * step as f64 + corner as f64
    }
}

impl SupervisorModel for NullSupervisor {
    fn step(&mut self, plant: &PlantSample) -> ReferenceSample {
        let mut s = ReferenceSample::default();
        for c in 0..4 {
            s.reference_rad[c] = NullSupervisor::reference(plant.header.step, c);
        }
        s
    }
}
