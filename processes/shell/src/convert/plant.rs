//! Conversions between `savgs_plant`'s port structs and the plant's samples.
//!
//! Not a module of savgs-shell (see the crate docs: savgs-shell cannot
//! depend on savgs-plant). Compile it where savgs-plant is visible with
//! `#[path = "<...>/processes/shell/src/convert/plant.rs"] mod convert_plant;`
//! (the plant process, the in-process runner, savgs-shell's tests), so that
//! the lock-step pipeline and the in-process run use the same code.
//!
//! The struct patterns below name every field without `..`: a field added to
//! a port struct fails to compile here until the sample carries it too.

// Each includer uses a subset of these functions.
#![allow(dead_code)]

use savgs_ipc_types::PlantSample;
use savgs_plant::{CornerOutput, LinkDrive, PlantEnergy, PlantInput, PlantOutput};
use savgs_shell::protocol::{LinkCmd, PlantModel};

/// The plant's output as a sample: header step and time from the output,
/// every field copied. The exchange then adds sender, incarnation, the links
/// and the reference flag with `savgs_shell::protocol::finish_plant_sample`.
pub fn plant_sample(out: &PlantOutput) -> PlantSample {
    let PlantOutput {
        step,
        t_s,
        speed_mps,
        speed_ref_mps,
        ax_mps2,
        pitch_rad,
        pitch_rate_rad_s,
        roll_rad,
        heave_m,
        clearance_front_m,
        clearance_rear_m,
        clearance_front_axle_m,
        clearance_rear_axle_m,
        throttle,
        brake,
        corners,
        energy,
    } = *out;
    let mut s = PlantSample {
        speed_mps,
        speed_ref_mps,
        ax_mps2,
        pitch_rad,
        pitch_rate_rad_s,
        roll_rad,
        heave_m,
        clearance_front_m,
        clearance_rear_m,
        clearance_front_axle_m,
        clearance_rear_axle_m,
        throttle,
        brake,
        ..PlantSample::default()
    };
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
    let PlantEnergy {
        engine_in_j,
        link_port_in_j,
        aero_out_j,
        tire_slip_out_j,
        strut_damper_out_j,
        tire_radial_damping_out_j,
        differential_out_j,
        brakes_out_j,
        unpowered_link_friction_out_j,
        tire_rolling_out_j,
        link_lock_out_j,
        kinetic_j,
        gravitational_j,
        spring_j,
        error_j,
    } = energy;
    s.energy_engine_in_j = engine_in_j;
    s.energy_link_port_in_j = link_port_in_j;
    s.energy_aero_out_j = aero_out_j;
    s.energy_tire_slip_out_j = tire_slip_out_j;
    s.energy_strut_damper_out_j = strut_damper_out_j;
    s.energy_tire_radial_damping_out_j = tire_radial_damping_out_j;
    s.energy_differential_out_j = differential_out_j;
    s.energy_brakes_out_j = brakes_out_j;
    s.energy_unpowered_link_friction_out_j = unpowered_link_friction_out_j;
    s.energy_tire_rolling_out_j = tire_rolling_out_j;
    s.energy_link_lock_out_j = link_lock_out_j;
    s.energy_kinetic_j = kinetic_j;
    s.energy_gravitational_j = gravitational_j;
    s.energy_spring_j = spring_j;
    s.energy_error_j = error_j;
    s
}

/// The library's link drive for a shell link command.
pub fn link_drive(cmd: LinkCmd) -> LinkDrive {
    match cmd {
        LinkCmd::Locked => LinkDrive::Locked,
        LinkCmd::Torque(t) => LinkDrive::Torque(t),
        LinkCmd::Unpowered => LinkDrive::Unpowered,
    }
}

/// The inverse of [`link_drive`].
pub fn link_cmd(drive: LinkDrive) -> LinkCmd {
    match drive {
        LinkDrive::Locked => LinkCmd::Locked,
        LinkDrive::Torque(t) => LinkCmd::Torque(t),
        LinkDrive::Unpowered => LinkCmd::Unpowered,
    }
}

/// The plant's input for a period: how each corner is driven (from the
/// drives' samples and the corners' state, decided by the exchange).
pub fn plant_input(links: &[LinkCmd; 4]) -> PlantInput {
    PlantInput { links: links.map(link_drive) }
}

/// `savgs_plant::Plant` as the shell's plant model.
pub struct PlantActor(pub savgs_plant::Plant);

impl PlantModel for PlantActor {
    fn initial(&mut self) -> PlantSample {
        plant_sample(&self.0.output())
    }

    fn step(&mut self, links: &[LinkCmd; 4]) -> Result<PlantSample, String> {
        Ok(plant_sample(&self.0.step(&plant_input(links))))
    }
}
