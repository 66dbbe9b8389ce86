//! Conversions between `savgs_plant`'s port structs and the plant's samples,
//! and the sample encoding of a link command.

use crate::protocol::PlantModel;
use savgs_ipc_types::{PlantSample, LINK_LOCKED, LINK_TORQUE, LINK_UNPOWERED};
use savgs_plant::{CornerOutput, LinkDrive, PlantInput, PlantOutput};

/// The plant's output as a sample: header step and time from the output,
/// the chassis state and energy ledger copied whole, each corner's outputs
/// into the per-corner arrays. The exchange then adds sender, incarnation,
/// the links and the reference flag with [`crate::protocol::finish_plant_sample`].
pub fn plant_sample(out: &PlantOutput) -> PlantSample {
    let PlantOutput { step, t_s, chassis, corners, energy } = *out;
    let mut s = PlantSample { chassis, energy, ..PlantSample::default() };
    s.header.step = step;
    s.header.sim_time_s = t_s;
    for (c, corner) in corners.iter().enumerate() {
        let CornerOutput {
            link_angle_rad,
            link_speed_rad_s,
            link_accel_rad_s2,
            strut_force_n,
            strut_length_m,
            tire_load_n,
            wishbone_angle_rad,
            wheel_speed_rad_s,
            tire_fx_n,
            installation_ratio,
            link_port_work_j,
        } = *corner;
        s.link_angle_rad[c] = link_angle_rad;
        s.link_speed_rad_s[c] = link_speed_rad_s;
        s.link_accel_rad_s2[c] = link_accel_rad_s2;
        s.strut_force_n[c] = strut_force_n;
        s.strut_length_m[c] = strut_length_m;
        s.tire_load_n[c] = tire_load_n;
        s.wishbone_angle_rad[c] = wishbone_angle_rad;
        s.wheel_speed_rad_s[c] = wheel_speed_rad_s;
        s.tire_fx_n[c] = tire_fx_n;
        s.installation_ratio[c] = installation_ratio;
        s.link_port_work_j[c] = link_port_work_j;
    }
    s
}

/// A link command as the plant sample records it: the `link_drive` code
/// ([`LINK_LOCKED`], [`LINK_TORQUE`], [`LINK_UNPOWERED`]) and
/// `link_torque_nm` (0 unless driven by a torque).
pub fn link_code(link: LinkDrive) -> (u32, f64) {
    match link {
        LinkDrive::Locked => (LINK_LOCKED, 0.0),
        LinkDrive::Torque(t) => (LINK_TORQUE, t),
        LinkDrive::Unpowered => (LINK_UNPOWERED, 0.0),
    }
}

/// The plant's input for a period: how each corner is driven (decided by
/// the exchange from the drives' samples and the corners' state).
pub fn plant_input(links: &[LinkDrive; 4]) -> PlantInput {
    PlantInput { links: *links }
}

/// `savgs_plant::Plant` as the shell's plant model.
pub struct PlantActor(pub savgs_plant::Plant);

impl PlantModel for PlantActor {
    fn initial(&mut self) -> PlantSample {
        plant_sample(&self.0.output())
    }

    fn step(&mut self, links: &[LinkDrive; 4]) -> Result<PlantSample, String> {
        Ok(plant_sample(&self.0.step(&plant_input(links))))
    }
}
