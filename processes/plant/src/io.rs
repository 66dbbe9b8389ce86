//! The plant's port: what it takes each actuator period and what it gives.
//! Arrays of four are indexed by `savgs_config::Corner as usize`.

/// How one corner's link is driven during the next actuator period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinkDrive {
    /// The link is rigid at link rotation 0: the original passive car with a
    /// conventional strut mount.
    Locked,
    /// A live drive applies this torque to the link about G [N m], held over
    /// the period (positive increases the link rotation theta).
    Torque(f64),
    /// The drive is dead or switched off: no actuator torque, only the
    /// passive braking of the unpowered actuator, its safe state (back-emf
    /// into the phases' circuit, friction, windage; `safe_state`). The strut
    /// force drives the link back to link rotation 0 (fail-safe reversion).
    Unpowered,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantInput {
    pub links: [LinkDrive; 4],
}

/// Per-corner sensors and states at the end of a step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CornerOutput {
    /// Link rotation theta = th_SL - th_SL_se [rad] (0 = passive position).
    pub link_angle_rad: f64,
    /// d theta / dt [rad/s].
    pub link_speed_rad_s: f64,
    /// d^2 theta / dt^2 at the sample instant [rad/s^2], for the drive's
    /// extrapolation of the link speed over the next period.
    pub link_accel_rad_s2: f64,
    /// Spring-damper force along the strut, positive in compression [N].
    pub strut_force_n: f64,
    /// Strut length l_SD = |EF| [m] (eq. 8).
    pub strut_length_m: f64,
    /// Vertical tire load, positive pressing on the road [N].
    pub tire_load_n: f64,
    /// Lower wishbone angle th_LW [rad] (eq. 9).
    pub wishbone_angle_rad: f64,
    /// Wheel spin speed [rad/s].
    pub wheel_speed_rad_s: f64,
    /// Longitudinal tire force on the car, positive forward [N].
    pub tire_fx_n: f64,
    /// Installation ratio at the current state, as a positive number:
    /// -dl_SD/dz_I, strut compression per unit of wheel bump [-] (0.56 at
    /// static equilibrium, Table I).
    pub installation_ratio: f64,
    /// Work done by the actuator torque on this link since t = 0 [J]
    /// (the link port, counted once: sum of T * d theta).
    pub link_port_work_j: f64,
}

/// The plant's energy ledger (paper eq. 26), every term integrated on its
/// own since t = 0 [J]. The actuator drives keep their own ledger; the link
/// port joins the two.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantEnergy {
    /// Engine work into the powertrain.
    pub engine_in_j: f64,
    /// Actuator work into the four links (sum of the corners' port work).
    pub link_port_in_j: f64,
    pub aero_out_j: f64,
    pub tire_slip_out_j: f64,
    pub strut_damper_out_j: f64,
    pub tire_radial_damping_out_j: f64,
    pub differential_out_j: f64,
    pub brakes_out_j: f64,
    /// Heat of unpowered actuators on their links: the safe state's
    /// electrical braking (copper, resistor, iron), rotor friction and
    /// windage, and the back-driven gearbox's loss.
    pub unpowered_link_friction_out_j: f64,
    /// Tire rolling resistance.
    pub tire_rolling_out_j: f64,
    /// Kinetic energy of a link that was moving when its drive switched to
    /// `Locked` (the link is frozen where it is).
    pub link_lock_out_j: f64,
    /// Kinetic energy of all bodies, rotors included, now.
    pub kinetic_j: f64,
    /// Gravitational potential energy of all bodies, now (0 at t = 0).
    pub gravitational_j: f64,
    /// Energy stored in struts, anti-roll bars and tire radial springs, now.
    pub spring_j: f64,
    /// E_err of eq. (26) for the plant alone: inputs - outputs - (E_sys(t) - E_sys(0)).
    pub error_j: f64,
}

/// Everything the other actors and the reports need, at time `t_s`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantOutput {
    pub step: u64,
    pub t_s: f64,
    /// Forward speed of the chassis [m/s].
    pub speed_mps: f64,
    /// The manoeuvre's reference speed [m/s].
    pub speed_ref_mps: f64,
    /// Longitudinal acceleration of the chassis (sensor, chassis frame) [m/s^2].
    pub ax_mps2: f64,
    /// Pitch angle, positive nose-up [rad].
    pub pitch_rad: f64,
    /// Pitch rate, positive nose-up [rad/s].
    pub pitch_rate_rad_s: f64,
    /// Roll angle, positive right side down [rad].
    pub roll_rad: f64,
    /// Heave of the chassis centre of mass from static equilibrium, up [m].
    pub heave_m: f64,
    /// Ground clearance at the front and rear ends of the underbody [m].
    pub clearance_front_m: f64,
    pub clearance_rear_m: f64,
    /// Ground clearance of the underbody below the front and rear axles [m].
    pub clearance_front_axle_m: f64,
    pub clearance_rear_axle_m: f64,
    /// Driver commands (pedals), 0..1; the brake acting on the wheels lags
    /// the brake pedal by the pressure build-up.
    pub throttle: f64,
    pub brake: f64,
    pub corners: [CornerOutput; 4],
    pub energy: PlantEnergy,
}
