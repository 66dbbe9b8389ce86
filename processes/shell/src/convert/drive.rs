//! Conversions between `savgs_drive`'s port structs and the drive's samples.

use crate::protocol::DriveModel;
use savgs_config::maneuver::ActuatorEnvelope;
use savgs_config::{Corner, Preset};
use savgs_drive::{DriveEnergy, DriveInput, DriveOutput};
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
        ax_mps2: plant.ax_mps2,
        envelope,
    }
}

/// The drive's output as a sample body; the exchange adds the header,
/// corner and reference with [`crate::protocol::finish_drive_sample`].
pub fn drive_sample(out: &DriveOutput) -> DriveSample {
    let DriveOutput {
        link_torque_nm,
        reference_used_rad,
        i_d_a,
        i_q_a,
        i_dm_a,
        i_qm_a,
        v_d_v,
        v_q_v,
        modulation,
        dc_power_w,
        bridge_loss_w,
        copper_loss_w,
        core_loss_w,
        stray_loss_w,
        mechanical_loss_w,
        gearbox_loss_w,
        rotor_speed_rad_s,
        limits,
        energy,
        modulation_max,
        link_power_w,
        i_qm_ref_a,
        current_limit_a,
        link_torque_limit_nm,
    } = *out;
    let DriveEnergy {
        dc_in_j,
        link_work_out_j,
        bridge_loss_j,
        copper_loss_j,
        core_loss_j,
        stray_loss_j,
        mechanical_loss_j,
        gearbox_loss_j,
        magnetic_j,
        error_j,
    } = energy;
    DriveSample {
        limit_flags: limits.0,
        link_torque_nm,
        reference_used_rad,
        i_d_a,
        i_q_a,
        i_dm_a,
        i_qm_a,
        v_d_v,
        v_q_v,
        modulation,
        dc_power_w,
        bridge_loss_w,
        copper_loss_w,
        core_loss_w,
        stray_loss_w,
        mechanical_loss_w,
        gearbox_loss_w,
        rotor_speed_rad_s,
        energy_dc_in_j: dc_in_j,
        energy_link_work_out_j: link_work_out_j,
        energy_bridge_loss_j: bridge_loss_j,
        energy_copper_loss_j: copper_loss_j,
        energy_core_loss_j: core_loss_j,
        energy_stray_loss_j: stray_loss_j,
        energy_mechanical_loss_j: mechanical_loss_j,
        energy_gearbox_loss_j: gearbox_loss_j,
        energy_magnetic_j: magnetic_j,
        energy_error_j: error_j,
        modulation_max,
        link_power_w,
        i_qm_ref_a,
        current_limit_a,
        link_torque_limit_nm,
        ..DriveSample::default()
    }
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
