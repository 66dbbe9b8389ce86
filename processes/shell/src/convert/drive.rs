//! Conversions between `savgs_drive`'s port structs and the drive's samples.

use crate::protocol::DriveModel;
use savgs_config::maneuver::ActuatorEnvelope;
use savgs_config::{Corner, Preset};
use savgs_drive::{DriveInput, DriveOutput};
use savgs_ipc_types::{DriveSample, PlantSample};

/// The drive's input for the period starting at plant sample `plant`:
/// its corner's link state, the car's a_x, the reference the exchange gave
/// it ([`crate::ReferenceLine::reference_for`]) and the envelope.
pub fn drive_input(plant: &PlantSample, corner: Corner, reference_rad: Option<f64>, envelope: ActuatorEnvelope) -> DriveInput {
    let c = corner as usize;
    DriveInput {
        link_angle_rad: plant.link_angle_rad[c],
        link_speed_rad_s: plant.link_speed_rad_s[c],
        link_accel_rad_s2: plant.link_accel_rad_s2[c],
        reference_rad,
        ax_mps2: plant.chassis.ax_mps2,
        envelope,
    }
}

/// The drive's output as a sample body; the exchange adds the header,
/// corner and reference with [`crate::protocol::finish_drive_sample`].
pub fn drive_sample(out: &DriveOutput) -> DriveSample {
    let DriveOutput { limits, period } = *out;
    DriveSample { limit_flags: limits.0, period, ..DriveSample::default() }
}

/// `savgs_drive::Drive` as the shell's drive model.
pub struct DriveActor {
    pub drive: savgs_drive::Drive,
    pub corner: Corner,
    pub envelope: ActuatorEnvelope,
}

impl DriveActor {
    /// A drive starting (bumpless) from the link angle measured in `plant`.
    pub fn new(preset: &Preset, corner: Corner, envelope: ActuatorEnvelope, plant: &PlantSample) -> Result<DriveActor, String> {
        let drive = savgs_drive::Drive::new(preset, corner, plant.link_angle_rad[corner as usize]).map_err(|e| e.to_string())?;
        Ok(DriveActor { drive, corner, envelope })
    }
}

impl DriveModel for DriveActor {
    fn step(&mut self, plant: &PlantSample, reference: Option<f64>) -> Result<DriveSample, String> {
        Ok(drive_sample(&self.drive.step(&drive_input(plant, self.corner, reference, self.envelope))))
    }
}
