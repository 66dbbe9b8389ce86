//! Vehicle (plant) parameters: paper Table I plus every choice the paper
//! leaves open: corner hardpoints, inertias, tires, aero, powertrain, brakes,
//! the driver and the underbody points where ground clearance is measured.
//! File: `vehicle.toml`. Every value's source is a comment in the file.

use crate::{units, ConfigError, Ctx, Validate};
use serde::Deserialize;

/// A point of the front view (paper Fig. 6) of one corner: lateral distance
/// from the car's centreline, outward positive, and height relative to the
/// wheel centre at static equilibrium [m] (keys in mm).
pub type Point2 = [f64; 2];

fn mm2<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Point2, D::Error> {
    let v = <[f64; 2]>::deserialize(d)?;
    Ok([v[0] * 1e-3, v[1] * 1e-3])
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// Total mass [kg] (Table I: 1525).
    pub total_mass_kg: f64,
    /// Sprung mass [kg] (Table I: 1325).
    pub sprung_mass_kg: f64,
    /// Wheelbase [m] (Table I: 2600 mm).
    #[serde(rename = "wheelbase_mm", deserialize_with = "units::mm")]
    pub wheelbase_m: f64,
    /// Height of the centre of mass of the whole car [m] (Table I: 424 mm).
    #[serde(rename = "com_height_mm", deserialize_with = "units::mm")]
    pub com_height_m: f64,
    /// Share of the total weight on the front axle [-] (Table I: 43 %).
    #[serde(rename = "front_weight_percent", deserialize_with = "units::percent")]
    pub front_weight_fraction: f64,
    /// Gravitational acceleration [m/s^2].
    pub gravity_mps2: f64,
    /// Sprung-mass roll inertia about its centre of mass [kg m^2].
    pub roll_inertia_kg_m2: f64,
    /// Sprung-mass pitch inertia about its centre of mass [kg m^2].
    pub pitch_inertia_kg_m2: f64,
    /// Sprung-mass yaw inertia about its centre of mass [kg m^2].
    pub yaw_inertia_kg_m2: f64,
    pub front: Axle,
    pub rear: Axle,
    pub tire: Tire,
    pub aero: Aero,
    pub powertrain: Powertrain,
    pub brakes: Brakes,
    pub driver: Driver,
    pub clearance: Clearance,
}

/// One axle: wheels, spring-damper, anti-roll bar and the front-view
/// hardpoints of its (left; the right is the mirror image) corner.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axle {
    /// Track width [m].
    #[serde(rename = "track_mm", deserialize_with = "units::mm")]
    pub track_m: f64,
    /// Unsprung mass of one corner (wheel, tire, upright, brake, half the
    /// wishbones), lumped at the wheel centre [kg].
    pub unsprung_mass_kg: f64,
    /// Unloaded tire radius [m].
    #[serde(rename = "tire_radius_mm", deserialize_with = "units::mm")]
    pub tire_radius_m: f64,
    /// Effective rolling radius (kinematic radius of the slip velocity) [m].
    #[serde(rename = "rolling_radius_mm", deserialize_with = "units::mm")]
    pub rolling_radius_m: f64,
    /// Spin inertia of one wheel with tire, disc and hub [kg m^2].
    pub wheel_inertia_kg_m2: f64,
    /// Strut spring stiffness k_SD [N/m] (Table I: 92 / 158 N/mm).
    #[serde(rename = "spring_stiffness_n_per_mm", deserialize_with = "units::n_per_mm")]
    pub spring_stiffness_n_per_m: f64,
    /// Strut damper coefficient (linear, along the strut) [N s/m].
    #[serde(rename = "damper_ns_per_mm", deserialize_with = "units::ns_per_mm")]
    pub damper_ns_per_m: f64,
    /// Anti-roll bar rate, as a force per metre of left-right wheel-travel
    /// difference at the wheel centres [N/m].
    #[serde(rename = "antiroll_n_per_mm", deserialize_with = "units::n_per_mm")]
    pub antiroll_n_per_m: f64,
    /// Side-view slope of the wheel-centre path: forward travel of the wheel
    /// centre per unit bump travel, as an angle (inclined wishbone pivot axes)
    /// [rad]. Positive = the wheel moves forward in bump.
    #[serde(rename = "side_view_angle_deg", deserialize_with = "units::deg")]
    pub side_view_angle_rad: f64,
    /// Wheel travel (bump and rebound) over which the four-bar must close [m].
    #[serde(rename = "travel_mm", deserialize_with = "units::mm")]
    pub travel_m: f64,
    /// Front-view hardpoints (paper Fig. 6), [lateral from centreline, height
    /// above the wheel centre] at static equilibrium [m].
    pub hardpoints: Hardpoints,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hardpoints {
    /// A: lower wishbone pivot (chassis).
    #[serde(rename = "lower_pivot_mm", deserialize_with = "mm2")]
    pub lower_pivot: Point2,
    /// B: lower ball joint (upright).
    #[serde(rename = "lower_ball_joint_mm", deserialize_with = "mm2")]
    pub lower_ball_joint: Point2,
    /// C: upper wishbone pivot (chassis).
    #[serde(rename = "upper_pivot_mm", deserialize_with = "mm2")]
    pub upper_pivot: Point2,
    /// D: upper ball joint (upright).
    #[serde(rename = "upper_ball_joint_mm", deserialize_with = "mm2")]
    pub upper_ball_joint: Point2,
    /// G: single-link pivot (chassis).
    #[serde(rename = "link_pivot_mm", deserialize_with = "mm2")]
    pub link_pivot: Point2,
    /// AE*: distance from A along the lower wishbone to the foot E* of the
    /// strut's lower eye [m].
    #[serde(rename = "strut_eye_along_mm", deserialize_with = "units::mm")]
    pub ae_star_m: f64,
    /// EE*: offset of the strut's lower eye E from the wishbone line,
    /// positive below it [m].
    #[serde(rename = "strut_eye_offset_mm", deserialize_with = "units::mm")]
    pub ee_star_m: f64,
}

/// Pacejka Magic Formula tire (one set for the four wheels) with radial
/// spring-damper and transient slip.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tire {
    /// Radial stiffness [N/m] (Table I: 275 N/mm).
    #[serde(rename = "radial_stiffness_n_per_mm", deserialize_with = "units::n_per_mm")]
    pub radial_stiffness_n_per_m: f64,
    /// Radial damping [N s/m].
    #[serde(rename = "radial_damping_ns_per_mm", deserialize_with = "units::ns_per_mm")]
    pub radial_damping_ns_per_m: f64,
    /// Nominal load F_z0 of the load sensitivity [N].
    pub nominal_load_n: f64,
    /// Peak friction at the nominal load, longitudinal / lateral [-].
    pub mu_x: f64,
    pub mu_y: f64,
    /// Load sensitivity of the friction: mu(F_z) = mu (1 + load_sensitivity dfz).
    pub load_sensitivity: f64,
    /// Shape factors C_x, C_y and curvature factors E_x, E_y.
    pub shape_x: f64,
    pub shape_y: f64,
    pub curvature_x: f64,
    pub curvature_y: f64,
    /// Slip stiffness per unit load: dF_x/dkappa / F_z [-], dF_y/dalpha / F_z [1/rad].
    pub slip_stiffness_x: f64,
    pub cornering_stiffness_y: f64,
    /// Combined-slip weighting B_x_alpha, B_y_kappa of the cosine weighting functions.
    pub combined_b_x_alpha: f64,
    pub combined_b_y_kappa: f64,
    /// Relaxation lengths of the transient slip [m].
    #[serde(rename = "relaxation_x_mm", deserialize_with = "units::mm")]
    pub relaxation_x_m: f64,
    #[serde(rename = "relaxation_y_mm", deserialize_with = "units::mm")]
    pub relaxation_y_m: f64,
    /// Low-speed damping of the contact, per unit load [s/m], faded out
    /// linearly above `low_speed_kmh`.
    pub low_speed_damping_s_per_m: f64,
    #[serde(rename = "low_speed_kmh", deserialize_with = "units::kmh")]
    pub low_speed_mps: f64,
    /// Rolling-resistance coefficient [-].
    pub rolling_resistance: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Aero {
    pub air_density_kg_m3: f64,
    /// Drag area C_d A [m^2].
    pub drag_area_m2: f64,
    /// Downforce area C_z A [m^2].
    pub downforce_area_m2: f64,
    /// Share of the downforce acting at the front axle [-].
    #[serde(rename = "downforce_front_percent", deserialize_with = "units::percent")]
    pub downforce_front_fraction: f64,
    /// Height above ground of the drag's line of action at static equilibrium [m].
    #[serde(rename = "drag_height_mm", deserialize_with = "units::mm")]
    pub drag_height_m: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Powertrain {
    /// Maximum engine torque [N m].
    pub engine_max_torque_nm: f64,
    /// Maximum engine power [W].
    #[serde(rename = "engine_max_power_kw", deserialize_with = "units::kw")]
    pub engine_max_power_w: f64,
    /// First gear and final drive: the ratio of the torque-limited part of
    /// the envelope at the differential carrier.
    pub first_gear_ratio: f64,
    pub final_drive_ratio: f64,
    /// Efficiency from the crankshaft to the carrier [-].
    pub driveline_efficiency: f64,
    /// Engine, flywheel, gearbox and propeller shaft inertia reflected to
    /// the differential carrier [kg m^2].
    pub carrier_inertia_kg_m2: f64,
    /// Viscous coupling between the rear half shafts [N m s/rad].
    pub diff_viscous_nm_s_per_rad: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Brakes {
    /// Brake torque of all four wheels at full pedal [N m].
    pub max_total_torque_nm: f64,
    /// Share of the brake torque on the front axle [-].
    #[serde(rename = "front_percent", deserialize_with = "units::percent")]
    pub front_fraction: f64,
    /// Wheel speed below which the brake torque fades linearly to zero [rad/s].
    pub smoothing_rad_s: f64,
    /// Anti-lock: the brake torque of a wheel fades linearly from full at
    /// longitudinal slip -abs_slip_start to zero at -abs_slip_end [-].
    pub abs_slip_start: f64,
    pub abs_slip_end: f64,
    /// Time constant of the hydraulic pressure build-up: the applied brake
    /// follows the pedal as a first-order lag (0: instantaneous) [s].
    pub pressure_time_constant_s: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Driver {
    /// Proportional gain on the speed error [1/s].
    pub kp_per_s: f64,
    /// Integral gain on the speed error [1/s^2].
    pub ki_per_s2: f64,
    /// Brake pedal held while the reference is at rest [-].
    pub hold_brake: f64,
    /// Preview of the planned deceleration: while the reference brakes now
    /// or within this time, the driver feeds forward the reference
    /// acceleration this far ahead (anticipating the brake lag) [s].
    pub brake_anticipation_s: f64,
}

/// Underbody points where the ground clearance is measured.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Clearance {
    /// Front end of the underbody, ahead of the front axle [m].
    #[serde(rename = "front_overhang_mm", deserialize_with = "units::mm")]
    pub front_overhang_m: f64,
    /// Rear end of the underbody, behind the rear axle [m].
    #[serde(rename = "rear_overhang_mm", deserialize_with = "units::mm")]
    pub rear_overhang_m: f64,
    /// Static clearance at the front end, below the front axle, below the
    /// rear axle and at the rear end [m].
    #[serde(rename = "front_end_mm", deserialize_with = "units::mm")]
    pub front_end_m: f64,
    #[serde(rename = "front_axle_mm", deserialize_with = "units::mm")]
    pub front_axle_m: f64,
    #[serde(rename = "rear_axle_mm", deserialize_with = "units::mm")]
    pub rear_axle_m: f64,
    #[serde(rename = "rear_end_mm", deserialize_with = "units::mm")]
    pub rear_end_m: f64,
}

fn dist(a: Point2, b: Point2) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

impl Validate for Hardpoints {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        let pts = [
            ("lower_pivot_mm", self.lower_pivot),
            ("lower_ball_joint_mm", self.lower_ball_joint),
            ("upper_pivot_mm", self.upper_pivot),
            ("upper_ball_joint_mm", self.upper_ball_joint),
            ("link_pivot_mm", self.link_pivot),
        ];
        for (k, p) in pts {
            ctx.range(k, p[0] * 1e3, 0.0, 2000.0)?;
            ctx.range(k, p[1] * 1e3, -1000.0, 1000.0)?;
        }
        ctx.range("strut_eye_along_mm", self.ae_star_m * 1e3, 1.0, 2000.0)?;
        ctx.range("strut_eye_offset_mm", self.ee_star_m * 1e3, -200.0, 200.0)?;
        let l_ab = dist(self.lower_pivot, self.lower_ball_joint);
        if l_ab < 0.1 {
            return Err(ctx.invalid("lower_ball_joint_mm", l_ab * 1e3, "lower wishbone (A to B) must be at least 100 mm long"));
        }
        if dist(self.upper_pivot, self.upper_ball_joint) < 0.1 {
            return Err(ctx.invalid(
                "upper_ball_joint_mm",
                dist(self.upper_pivot, self.upper_ball_joint) * 1e3,
                "upper wishbone (C to D) must be at least 100 mm long",
            ));
        }
        if self.upper_ball_joint[1] <= self.lower_ball_joint[1] + 0.05 {
            return Err(ctx.invalid("upper_ball_joint_mm", self.upper_ball_joint[1] * 1e3, "must be at least 50 mm above the lower ball joint"));
        }
        if self.lower_pivot[0] >= self.lower_ball_joint[0] || self.upper_pivot[0] >= self.upper_ball_joint[0] {
            return Err(ctx.invalid("lower_pivot_mm", self.lower_pivot[0] * 1e3, "the wishbone pivots must lie inboard of their ball joints"));
        }
        if self.ae_star_m > l_ab {
            return Err(ctx.invalid(
                "strut_eye_along_mm",
                self.ae_star_m * 1e3,
                format!("must not exceed the lower wishbone length {:.1} mm", l_ab * 1e3),
            ));
        }
        Ok(())
    }
}

impl Axle {
    /// The strut's lower eye E at static equilibrium (docs/model.md, "Link geometry").
    pub fn strut_lower_eye(&self) -> Point2 {
        let h = &self.hardpoints;
        let th = (h.lower_ball_joint[1] - h.lower_pivot[1]).atan2(h.lower_ball_joint[0] - h.lower_pivot[0]);
        [h.lower_pivot[0] + h.ae_star_m * th.cos() + h.ee_star_m * th.sin(), h.lower_pivot[1] + h.ae_star_m * th.sin() - h.ee_star_m * th.cos()]
    }

    /// |EG| at static equilibrium: the strut length with a zero-length link [m].
    pub fn strut_eye_to_link_pivot(&self) -> f64 {
        dist(self.strut_lower_eye(), self.hardpoints.link_pivot)
    }
}

impl Validate for Axle {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.range("track_mm", self.track_m * 1e3, 500.0, 3000.0)?;
        ctx.range("unsprung_mass_kg", self.unsprung_mass_kg, 1.0, 500.0)?;
        ctx.range("tire_radius_mm", self.tire_radius_m * 1e3, 150.0, 800.0)?;
        ctx.range("rolling_radius_mm", self.rolling_radius_m * 1e3, 150.0, 800.0)?;
        if self.rolling_radius_m > self.tire_radius_m {
            return Err(ctx.invalid("rolling_radius_mm", self.rolling_radius_m * 1e3, "must not exceed tire_radius_mm"));
        }
        ctx.range("wheel_inertia_kg_m2", self.wheel_inertia_kg_m2, 0.05, 50.0)?;
        ctx.range("spring_stiffness_n_per_mm", self.spring_stiffness_n_per_m * 1e-3, 1.0, 1000.0)?;
        ctx.range("damper_ns_per_mm", self.damper_ns_per_m * 1e-3, 0.0, 100.0)?;
        ctx.range("antiroll_n_per_mm", self.antiroll_n_per_m * 1e-3, 0.0, 1000.0)?;
        ctx.range("side_view_angle_deg", self.side_view_angle_rad.to_degrees(), -20.0, 20.0)?;
        ctx.range("travel_mm", self.travel_m * 1e3, 5.0, 300.0)?;
        let hctx = ctx.sub("hardpoints");
        self.hardpoints.validate(&hctx)?;
        let h = &self.hardpoints;
        if (h.lower_ball_joint[0] - self.track_m / 2.0).abs() > 0.25 {
            return Err(hctx.invalid(
                "lower_ball_joint_mm",
                h.lower_ball_joint[0] * 1e3,
                format!("must lie within 250 mm of the wheel centre (half track {:.1} mm)", self.track_m * 5e2),
            ));
        }
        // A coil-over needs room for its spring and stroke: the strut (E to
        // G) must be much longer than any link the actuator may fit (the
        // plant checks the actual link length against it).
        let eg = self.strut_eye_to_link_pivot();
        if eg < 0.15 {
            return Err(hctx.invalid(
                "link_pivot_mm",
                format!("{:?}", [h.link_pivot[0] * 1e3, h.link_pivot[1] * 1e3]),
                format!("strut from lower eye to link pivot is {:.1} mm; must be at least 150 mm", eg * 1e3),
            ));
        }
        // The four-bar A-B-D-C must close over the whole wheel travel.
        let l_ab = dist(h.lower_pivot, h.lower_ball_joint);
        let l_bd = dist(h.lower_ball_joint, h.upper_ball_joint);
        let l_cd = dist(h.upper_pivot, h.upper_ball_joint);
        let th0 = (h.lower_ball_joint[1] - h.lower_pivot[1]).atan2(h.lower_ball_joint[0] - h.lower_pivot[0]);
        let dth = (self.travel_m / l_ab).min(1.0);
        for i in 0..=20 {
            let th = th0 - dth + 2.0 * dth * i as f64 / 20.0;
            let b = [h.lower_pivot[0] + l_ab * th.cos(), h.lower_pivot[1] + l_ab * th.sin()];
            let d = dist(b, h.upper_pivot);
            if d >= l_bd + l_cd || d <= (l_bd - l_cd).abs() {
                return Err(hctx.invalid(
                    "upper_pivot_mm",
                    format!("{:?}", [h.upper_pivot[0] * 1e3, h.upper_pivot[1] * 1e3]),
                    format!("the four-bar A-B-D-C does not close at lower wishbone angle {:.1} deg (within travel_mm)", th.to_degrees()),
                ));
            }
        }
        Ok(())
    }
}

impl Validate for Tire {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.range("radial_stiffness_n_per_mm", self.radial_stiffness_n_per_m * 1e-3, 10.0, 10_000.0)?;
        ctx.range("radial_damping_ns_per_mm", self.radial_damping_ns_per_m * 1e-3, 0.0, 100.0)?;
        ctx.range("nominal_load_n", self.nominal_load_n, 100.0, 100_000.0)?;
        ctx.range("mu_x", self.mu_x, 0.1, 3.0)?;
        ctx.range("mu_y", self.mu_y, 0.1, 3.0)?;
        ctx.range("load_sensitivity", self.load_sensitivity, -0.5, 0.0)?;
        ctx.range("shape_x", self.shape_x, 1.0, 2.0)?;
        ctx.range("shape_y", self.shape_y, 1.0, 2.0)?;
        ctx.range("curvature_x", self.curvature_x, -10.0, 1.0)?;
        ctx.range("curvature_y", self.curvature_y, -10.0, 1.0)?;
        ctx.range("slip_stiffness_x", self.slip_stiffness_x, 1.0, 100.0)?;
        ctx.range("cornering_stiffness_y", self.cornering_stiffness_y, 1.0, 100.0)?;
        ctx.range("combined_b_x_alpha", self.combined_b_x_alpha, 0.0, 100.0)?;
        ctx.range("combined_b_y_kappa", self.combined_b_y_kappa, 0.0, 100.0)?;
        ctx.range("relaxation_x_mm", self.relaxation_x_m * 1e3, 10.0, 2000.0)?;
        ctx.range("relaxation_y_mm", self.relaxation_y_m * 1e3, 10.0, 2000.0)?;
        ctx.range("low_speed_damping_s_per_m", self.low_speed_damping_s_per_m, 0.0, 100.0)?;
        ctx.range("low_speed_kmh", self.low_speed_mps * 3.6, 0.1, 50.0)?;
        ctx.range("rolling_resistance", self.rolling_resistance, 0.0, 0.1)
    }
}

impl Validate for Aero {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.range("air_density_kg_m3", self.air_density_kg_m3, 0.5, 2.0)?;
        ctx.range("drag_area_m2", self.drag_area_m2, 0.0, 5.0)?;
        ctx.range("downforce_area_m2", self.downforce_area_m2, -2.0, 10.0)?;
        ctx.range("downforce_front_percent", self.downforce_front_fraction * 1e2, 0.0, 100.0)?;
        ctx.range("drag_height_mm", self.drag_height_m * 1e3, 0.0, 2000.0)
    }
}

impl Validate for Powertrain {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.range("engine_max_torque_nm", self.engine_max_torque_nm, 10.0, 5000.0)?;
        ctx.range("engine_max_power_kw", self.engine_max_power_w * 1e-3, 1.0, 2000.0)?;
        ctx.range("first_gear_ratio", self.first_gear_ratio, 0.5, 10.0)?;
        ctx.range("final_drive_ratio", self.final_drive_ratio, 1.0, 10.0)?;
        ctx.range("driveline_efficiency", self.driveline_efficiency, 0.5, 1.0)?;
        ctx.range("carrier_inertia_kg_m2", self.carrier_inertia_kg_m2, 0.0, 100.0)?;
        ctx.range("diff_viscous_nm_s_per_rad", self.diff_viscous_nm_s_per_rad, 0.0, 1e4)
    }
}

impl Brakes {
    /// Brake torque on one wheel of the front or rear axle at full pedal
    /// [N m]: half its axle's share of `max_total_torque_nm`.
    pub fn wheel_max_torque_nm(&self, front: bool) -> f64 {
        let share = if front { self.front_fraction } else { 1.0 - self.front_fraction };
        0.5 * share * self.max_total_torque_nm
    }
}

impl Validate for Brakes {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.range("max_total_torque_nm", self.max_total_torque_nm, 100.0, 1e5)?;
        ctx.range("front_percent", self.front_fraction * 1e2, 0.0, 100.0)?;
        ctx.range("smoothing_rad_s", self.smoothing_rad_s, 1e-3, 100.0)?;
        ctx.range("abs_slip_start", self.abs_slip_start, 0.0, 1.0)?;
        ctx.range("abs_slip_end", self.abs_slip_end, 0.0, 1.0)?;
        if self.abs_slip_end <= self.abs_slip_start {
            return Err(ctx.invalid("abs_slip_end", self.abs_slip_end, "must exceed abs_slip_start"));
        }
        ctx.range("pressure_time_constant_s", self.pressure_time_constant_s, 0.0, 1.0)?;
        Ok(())
    }
}

impl Validate for Driver {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.range("kp_per_s", self.kp_per_s, 0.0, 100.0)?;
        ctx.range("ki_per_s2", self.ki_per_s2, 0.0, 100.0)?;
        ctx.range("hold_brake", self.hold_brake, 0.0, 1.0)?;
        ctx.range("brake_anticipation_s", self.brake_anticipation_s, 0.0, 1.0)
    }
}

impl Validate for Clearance {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.range("front_overhang_mm", self.front_overhang_m * 1e3, 0.0, 3000.0)?;
        ctx.range("rear_overhang_mm", self.rear_overhang_m * 1e3, 0.0, 3000.0)?;
        ctx.range("front_end_mm", self.front_end_m * 1e3, 10.0, 1000.0)?;
        ctx.range("front_axle_mm", self.front_axle_m * 1e3, 10.0, 1000.0)?;
        ctx.range("rear_axle_mm", self.rear_axle_m * 1e3, 10.0, 1000.0)?;
        ctx.range("rear_end_mm", self.rear_end_m * 1e3, 10.0, 1000.0)
    }
}

impl Validate for Vehicle {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.positive("total_mass_kg", self.total_mass_kg)?;
        ctx.positive("sprung_mass_kg", self.sprung_mass_kg)?;
        if self.sprung_mass_kg >= self.total_mass_kg {
            return Err(ctx.invalid("sprung_mass_kg", self.sprung_mass_kg, "must be less than total_mass_kg"));
        }
        ctx.range("wheelbase_mm", self.wheelbase_m * 1e3, 500.0, 10_000.0)?;
        ctx.range("com_height_mm", self.com_height_m * 1e3, 50.0, 3_000.0)?;
        ctx.range("front_weight_percent", self.front_weight_fraction * 1e2, 1.0, 99.0)?;
        ctx.range("gravity_mps2", self.gravity_mps2, 1.0, 30.0)?;
        ctx.positive("roll_inertia_kg_m2", self.roll_inertia_kg_m2)?;
        ctx.positive("pitch_inertia_kg_m2", self.pitch_inertia_kg_m2)?;
        ctx.positive("yaw_inertia_kg_m2", self.yaw_inertia_kg_m2)?;
        let (ix, iy, iz) = (self.roll_inertia_kg_m2, self.pitch_inertia_kg_m2, self.yaw_inertia_kg_m2);
        if ix > iy + iz || iy > ix + iz || iz > ix + iy {
            return Err(ctx.invalid("yaw_inertia_kg_m2", iz, "the principal inertias must satisfy the triangle inequality"));
        }
        self.front.validate(&ctx.sub("front"))?;
        self.rear.validate(&ctx.sub("rear"))?;
        let unsprung = 2.0 * (self.front.unsprung_mass_kg + self.rear.unsprung_mass_kg);
        if (unsprung - (self.total_mass_kg - self.sprung_mass_kg)).abs() > 1e-6 {
            return Err(ctx.sub("rear").invalid(
                "unsprung_mass_kg",
                self.rear.unsprung_mass_kg,
                format!(
                    "2 * (front + rear unsprung) = {unsprung} kg must equal total_mass_kg - sprung_mass_kg = {} kg",
                    self.total_mass_kg - self.sprung_mass_kg
                ),
            ));
        }
        // The sprung centre of mass must lie between the axles and above the
        // wheel centres for the Table I values to be reachable.
        let m = self.total_mass_kg;
        let x_front = (1.0 - self.front_weight_fraction) * self.wheelbase_m; // CoM behind the front axle
        let mu_f = 2.0 * self.front.unsprung_mass_kg;
        let mu_r = 2.0 * self.rear.unsprung_mass_kg;
        let xs = (m * x_front - mu_r * self.wheelbase_m) / self.sprung_mass_kg;
        if !(0.0..=self.wheelbase_m).contains(&xs) {
            return Err(ctx.invalid(
                "front_weight_percent",
                self.front_weight_fraction * 1e2,
                "puts the sprung centre of mass outside the wheelbase",
            ));
        }
        let zs = (m * self.com_height_m - mu_f * self.front.tire_radius_m - mu_r * self.rear.tire_radius_m) / self.sprung_mass_kg;
        if zs <= self.front.tire_radius_m.min(self.rear.tire_radius_m) * 0.5 {
            return Err(ctx.invalid("com_height_mm", self.com_height_m * 1e3, "puts the sprung centre of mass implausibly low"));
        }
        self.tire.validate(&ctx.sub("tire"))?;
        self.aero.validate(&ctx.sub("aero"))?;
        self.powertrain.validate(&ctx.sub("powertrain"))?;
        self.brakes.validate(&ctx.sub("brakes"))?;
        self.driver.validate(&ctx.sub("driver"))?;
        self.clearance.validate(&ctx.sub("clearance"))
    }
}
