//! Conversions between `savgs_supervisor`'s port structs and the samples.

use crate::protocol::SupervisorModel;
use savgs_ipc_types::{PlantSample, ReferenceSample};
use savgs_supervisor::{SupervisorInput, SupervisorOutput};

/// The supervisor's input from a plant sample.
pub fn supervisor_input(plant: &PlantSample) -> SupervisorInput {
    SupervisorInput {
        pitch_rad: plant.chassis.pitch_rad,
        pitch_rate_rad_s: plant.chassis.pitch_rate_rad_s,
        ax_mps2: plant.chassis.ax_mps2,
        link_angle_rad: plant.link_angle_rad,
    }
}

/// The supervisor's output as a sample body; the exchange adds the header
/// with [`crate::protocol::finish_reference_sample`].
pub fn reference_sample(out: &SupervisorOutput) -> ReferenceSample {
    let SupervisorOutput { reference_rad, blend_rad, delta_rad } = *out;
    ReferenceSample { reference_rad, blend_rad, delta_rad, ..ReferenceSample::default() }
}

/// `savgs_supervisor::Supervisor` as the shell's supervisor model.
pub struct SupervisorActor(pub savgs_supervisor::Supervisor);

impl SupervisorModel for SupervisorActor {
    fn step(&mut self, plant: &PlantSample) -> ReferenceSample {
        reference_sample(&self.0.step(&supervisor_input(plant)))
    }
}
