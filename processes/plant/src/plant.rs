//! The plant as a state machine: built from a preset and a manoeuvre at its
//! computed static equilibrium, advanced one actuator period at a time with
//! fixed RK4 substeps; every energy term is integrated as a state.

use crate::driver::{Driver, DriverModel, Pedals};
use crate::error::PlantError;
use crate::geometry::{CornerGeometry, HubTable};
use crate::io::{ChassisState, CornerOutput, LinkDrive, PlantEnergy, PlantInput, PlantOutput};
use crate::multibody::*;
use crate::powertrain;
use crate::safe_state::SafeCircuit;
use crate::tire;
use nalgebra::{SMatrix, SVector, Vector3};
use savgs_config::{Corner, Maneuver, Preset};

/// The full-vehicle plant.
#[derive(Debug, Clone)]
pub struct Plant {
    model: Model,
    maneuver: Maneuver,
    driver: Driver,
    state: State,
    step: u64,
    dt: f64,
    substeps: u32,
    substeps_low_speed: u32,
    inputs: Inputs,
    pedals: Pedals,
    /// The brake actually applied (0..1 of full torque): the pedal through
    /// the hydraulic pressure lag, see [`brake_pressure_step`].
    brake_applied: f64,
    /// exp(-dt / tau) of that lag for one actuator period.
    brake_decay: f64,
    /// Exact actuator work per link: sum of T (theta_end - theta_start).
    port_work: [f64; 4],
    lock_loss: f64,
    /// E_sys(0) and the gravitational energy at t = 0.
    e_sys0: f64,
    pe0: f64,
    /// Sprung centre-of-mass height at t = 0 and the chassis-frame points
    /// of the ground clearance (front end, front axle, rear axle, rear end).
    z0: f64,
    clearance_points: [[f64; 3]; 4],
    output: PlantOutput,
    /// What the evaluation of `output` left behind, at the current state.
    output_aux: Aux,
    /// That evaluation's state-only part, for the next step's first stage.
    output_eval: Option<StateEval>,
}

/// The part of an evaluation that depends on the state alone
/// ([`Model::assemble_state`], all terms explicit) and the factored mass
/// matrix, at `state` with the links `locked`. The first RK4 stage of the
/// next period starts at that same state (unless a stiff sub-step or a
/// locking link moved it) with new inputs: it then needs only the inputs'
/// terms and a solve, one evaluation of five saved.
#[derive(Debug, Clone)]
struct StateEval {
    state: State,
    locked: [bool; 4],
    assembly: Assembly,
    factor: Option<Factored>,
}

impl StateEval {
    /// The cached part, if it is of state `s` with the links `locked`.
    fn at(&self, s: &State, locked: [bool; 4]) -> Option<(&Assembly, &Option<Factored>)> {
        // Bit for bit: -0.0 and 0.0 count as different, NaN never matches.
        let same = self.locked == locked && self.state.iter().zip(s.iter()).all(|(a, b)| a.to_bits() == b.to_bits());
        same.then_some((&self.assembly, &self.factor))
    }
}

const ALL_LOCKED: [LinkDrive; 4] = [LinkDrive::Locked; 4];

/// A stiff term is taken explicitly while its |lambda| h stays within half
/// of RK4's stability limit on the negative real axis (2.785): a factor 2
/// in hand. Past that it is taken implicitly (see [`Plant::stiff_substep`]).
const EXPLICIT_LIMIT: f64 = 2.785 / 2.0;

/// exp(-dt / tau), the per-period decay of a first-order lag (0 when tau = 0).
fn brake_decay(tau_s: f64, dt: f64) -> f64 {
    if tau_s > 0.0 {
        (-dt / tau_s).exp()
    } else {
        0.0
    }
}

/// One period of the brake pressure build-up: the applied brake b follows
/// the pedal u as tau db/dt = u - b, discretised exactly for u held over
/// the period (decay = exp(-dt / tau)). The brake torques then scale with b.
fn brake_pressure_step(b: f64, u: f64, decay: f64) -> f64 {
    u + (b - u) * decay
}

impl Plant {
    /// The plant at its static equilibrium at the manoeuvre's start speed
    /// (computed by Newton's method on the equations of motion with zero
    /// accelerations, not settled by simulation), link rotations 0, step 0.
    pub fn new(preset: &Preset, maneuver: &Maneuver) -> Result<Plant, PlantError> {
        let (model, z_cg, clearance_points) = build_model(preset)?;
        let veh = &preset.vehicle;
        let v0 = maneuver.start_speed_mps;
        let (state, throttle) = equilibrium(&model, z_cg, v0)?;
        let r_f = veh.front.rolling_radius_m;
        let r_r = veh.rear.rolling_radius_m;
        let pt = &veh.powertrain;
        let dm = DriverModel {
            effective_mass_kg: veh.total_mass_kg
                + 2.0 * veh.front.wheel_inertia_kg_m2 / (r_f * r_f)
                + 2.0 * veh.rear.wheel_inertia_kg_m2 / (r_r * r_r)
                + pt.carrier_inertia_kg_m2 / (r_r * r_r),
            r0_n: veh.tire.rolling_resistance * veh.total_mass_kg * veh.gravity_mps2,
            r2_n_s2_per_m2: 0.5 * veh.aero.air_density_kg_m3 * veh.aero.drag_area_m2,
            drive_force_low_n: powertrain::carrier_torque_max(pt, 0.0) / r_r,
            drive_power_w: pt.engine_max_power_w * pt.driveline_efficiency,
            brake_force_n: veh.brakes.max_total_torque_nm * (veh.brakes.front_fraction / r_f + (1.0 - veh.brakes.front_fraction) / r_r),
        };
        let mut driver = Driver::new(veh.driver.clone(), dm);
        let f_drive = dm.drive_force_low_n.min(dm.drive_power_w / v0.abs().max(1e-3));
        driver.preset_force(&maneuver.reference(0.0), v0, throttle * f_drive);
        let inputs = Inputs { throttle, brake: 0.0, links: ALL_LOCKED };
        let mut aux = Aux::default();
        let _ = model.assemble(&state, &inputs, StiffTerms::INCLUDED, &mut aux);
        let mut plant = Plant {
            model,
            maneuver: maneuver.clone(),
            driver,
            state,
            step: 0,
            dt: 1.0 / preset.sim.actuator_rate_hz,
            substeps: preset.sim.plant_substeps,
            substeps_low_speed: preset.sim.plant_substeps_low_speed,
            inputs,
            pedals: Pedals { throttle, brake: 0.0 },
            brake_applied: 0.0,
            brake_decay: brake_decay(veh.brakes.pressure_time_constant_s, 1.0 / preset.sim.actuator_rate_hz),
            port_work: [0.0; 4],
            lock_loss: 0.0,
            e_sys0: aux.kinetic + aux.spring,
            pe0: aux.potential_gravity,
            z0: z_cg,
            clearance_points,
            output: PlantOutput::default(),
            output_aux: Aux::default(),
            output_eval: None,
        };
        (plant.output, plant.output_aux, plant.output_eval) = plant.compute_output();
        Ok(plant)
    }

    /// The sample at the current step.
    pub fn output(&self) -> PlantOutput {
        self.output
    }

    /// The fixed parameters of the equations of motion.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Advances one actuator period (`plant_substeps` RK4 steps with the
    /// inputs held) and returns the sample at step + 1.
    pub fn step(&mut self, input: &PlantInput) -> PlantOutput {
        let t = self.step as f64 * self.dt;
        let reference = self.maneuver.reference(t);
        let speed = self.output.chassis.speed_mps;
        let ahead = self.maneuver.reference(t + self.driver.params.brake_anticipation_s);
        self.pedals = self.driver.update(&reference, &ahead, speed, self.dt);
        let mut theta0 = [0.0; 4];
        for (c, d) in input.links.iter().enumerate() {
            let iv = NQ + ilink(c);
            if matches!(d, LinkDrive::Locked) && self.state[iv] != 0.0 {
                self.lock_loss += 0.5 * self.model.link_inertia * self.state[iv] * self.state[iv];
                self.state[iv] = 0.0;
            }
            theta0[c] = self.state[ilink(c)];
        }
        self.brake_applied = brake_pressure_step(self.brake_applied, self.pedals.brake, self.brake_decay);
        self.inputs = Inputs { throttle: self.pedals.throttle, brake: self.brake_applied, links: input.links };
        let low_speed = self.in_low_speed_regime();
        let n = if low_speed { self.substeps_low_speed } else { self.substeps };
        let h = self.dt / n as f64;
        let mut aux = Aux::default();
        for i in 0..n {
            // The first substep starts at the state of the last output (a link
            // locked since moved only its own speed, which no tire sees).
            let split = self.split(h, (i == 0).then_some(&self.output_aux));
            self.stiff_substep(&split, 0.5 * h);
            let s = self.state;
            let cached = self.output_eval.as_ref().filter(|_| i == 0 && !split.implicit_contact).and_then(|e| e.at(&s, locked(&self.inputs.links)));
            let k1 = match cached {
                Some((base, factor)) => {
                    let mut a = base.clone();
                    self.model.add_inputs(&s, &self.inputs, split.implicit_brakes, &mut a);
                    let acc = solve_or_nan(factor.as_ref(), &a.rhs);
                    Model::derivative_of(&s, &a, acc)
                }
                None => self.model.derivative(&s, &self.inputs, split, &mut aux),
            };
            let k2 = self.model.derivative(&(s + k1 * (0.5 * h)), &self.inputs, split, &mut aux);
            let k3 = self.model.derivative(&(s + k2 * (0.5 * h)), &self.inputs, split, &mut aux);
            let k4 = self.model.derivative(&(s + k3 * h), &self.inputs, split, &mut aux);
            self.state = s + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            self.stiff_substep(&split, 0.5 * h);
        }
        for (c, d) in input.links.iter().enumerate() {
            if let LinkDrive::Torque(tq) = d {
                self.port_work[c] += tq * (self.state[ilink(c)] - theta0[c]);
            }
        }
        self.step += 1;
        (self.output, self.output_aux, self.output_eval) = self.compute_output();
        self.output
    }

    /// The stiff dissipative terms over `tau` seconds with the coordinates
    /// held: the implicit half of a Strang splitting (these terms for
    /// tau = h/2, the rest of the model by RK4 for h, these terms for h/2
    /// again). Two terms are this stiff:
    /// - the brakes in their fade band, where a brake is a damper of rate
    ///   T_max / band on the wheel spin: an eigenvalue of about
    ///   -T_max / (band I_wheel), -14000 1/s at full pedal with the preset;
    /// - the tire's low-speed contact damping (below `tire.low_speed_kmh`),
    ///   a damper of rate c = low_speed_damping F_z on the contact's slip
    ///   speeds: about -R^2 c / I_wheel on the wheel spin, -2000 to -3000 1/s
    ///   at rest.
    ///
    /// Both are solved by backward Euler, which is stable for any rate and
    /// step and L-stable (a stopped wheel stays stopped): first the contact
    /// dampers (linear: the impulses lam = tau c J v1 on the slip speeds
    /// J q' give v1 = v0 - M^-1 J^T lam, so (1/(tau c) + J M^-1 J^T) lam = J v0,
    /// at most 8 x 8), then the brakes (piecewise linear in the wheel speed:
    /// impulses p = tau T(w1) with w1 = w0 + (B^T M^-1 B) p, B the spin
    /// columns, solved per wheel in closed form and iterated over the four
    /// wheels, which couple only weakly, through the chassis and the carrier).
    /// Outside the fade band a brake's torque does not depend on the speed,
    /// and its sub-step is exact.
    ///
    /// The books: with M held, an impulse P changes the kinetic energy by
    /// exactly P . (v0 + v1) / 2, which is booked as the heat of its term
    /// (contact damping as tire slip, brakes as brakes), so E_err is not
    /// touched by the splitting.
    fn stiff_substep(&mut self, split: &StiffTerms, tau: f64) {
        let braking = self.inputs.brake != 0.0 && split.implicit_brakes.iter().any(|b| *b);
        if !braking && !split.implicit_contact {
            return;
        }
        let (mass, mut dampers) = self.model.implicit_terms(&self.state);
        if !split.implicit_contact {
            dampers = dampers.map(|d| ContactDamper { rate: 0.0, ..d });
        }
        let Some(f) = mass.factor(locked(&self.inputs.links)) else {
            return;
        };
        let v0 = Model::v(&self.state);
        if dampers.iter().any(|d| d.rate != 0.0) {
            let mut u = [VecQ::zeros(); 8];
            let mut a = SMatrix::<f64, 8, 8>::identity();
            let mut b = SVector::<f64, 8>::zeros();
            for (i, d) in dampers.iter().enumerate() {
                if d.rate != 0.0 {
                    u[i] = f.solve(&d.row);
                    b[i] = d.row.dot(&v0);
                }
            }
            for (i, di) in dampers.iter().enumerate() {
                if di.rate == 0.0 {
                    continue;
                }
                a[(i, i)] = 1.0 / (tau * di.rate);
                for (j, dj) in dampers.iter().enumerate() {
                    if dj.rate != 0.0 {
                        a[(i, j)] += di.row.dot(&u[j]);
                    }
                }
            }
            let Some(ch) = a.cholesky() else {
                return;
            };
            let lam = ch.solve(&b);
            let mut dv = VecQ::zeros();
            for (i, ui) in u.iter().enumerate() {
                dv -= ui * lam[i];
            }
            let v1 = v0 + dv;
            let mid = (v0 + v1) * 0.5;
            let heat: f64 = dampers.iter().enumerate().map(|(i, d)| lam[i] * d.row.dot(&mid)).sum();
            for i in 0..NQ {
                self.state[NQ + i] = v1[i];
            }
            self.state[ien(E_SLIP)] += heat;
        }
        if braking {
            self.brake_impulses(&f, split, tau);
        }
    }

    /// Whether the car moves through the low-speed regime at the current
    /// sample: faster than 1 % of the tire's low speed (not at rest) and
    /// either slower than twice it or with a braked wheel within reach of
    /// its fade band in one coarse step (see [`Plant::split`]). There the
    /// period takes `plant_substeps_low_speed` steps: the tires' low-speed
    /// damping and the brakes' fade band are then resolved as they act
    /// (the brakes near their band still implicitly, in sub-steps that
    /// short), which the end of a stop and the launch need (their pitch
    /// transients depend on it), while the implicit sub-steps of the
    /// coarse step damp them at once. At rest and above the low-speed
    /// regime the coarse step holds.
    fn in_low_speed_regime(&self) -> bool {
        let low = self.model.tire.low_speed_mps;
        let o = &self.output;
        let moving = o.chassis.speed_mps.abs() > 0.01 * low
            || (0..4).any(|c| (o.corners[c].wheel_speed_rad_s * self.model.corners[c].rolling_radius).abs() > 0.01 * low);
        let h = self.dt / self.substeps as f64;
        let braked_near_band = self.brakes_near_band(h).iter().any(|b| *b);
        moving && (o.chassis.speed_mps.abs() < 2.0 * low || braked_near_band)
    }

    /// Which stiff terms the next substep of `h` takes implicitly: those
    /// whose |lambda| h would pass [`EXPLICIT_LIMIT`] and that can act
    /// within the step.
    /// - A brake, at |lambda| = T_max b / (band I_wheel), when its wheel can
    ///   reach its fade band within the step (|w| below the band plus h times
    ///   a bound on the wheel's angular acceleration: full brake torque and
    ///   the tire's peak force at twice the axle's static load). A brake on a
    ///   wheel that stays out of its band sees a torque independent of the
    ///   wheel speed and stays in the explicit step, where it is integrated
    ///   with the tire's slip dynamics it balances.
    /// - The contact damping, at |lambda| = R^2 c / I_wheel with the damping
    ///   at twice the axle's static load, when it acts on some tire at the
    ///   state (below the tire's low speed); the evaluations then leave it
    ///   out for the whole step.
    ///
    /// With the preset, the coarse 1 ms step takes both implicitly where
    /// they act (|lambda| h = 14 and 3.3); the 125 us low-speed step takes
    /// a brake near its band implicitly (1.74) and the contact damping
    /// explicitly (0.41).
    fn split(&self, h: f64, aux_here: Option<&Aux>) -> StiffTerms {
        let near = self.brakes_near_band(h);
        let band = self.model.brakes.smoothing_rad_s;
        let implicit_brakes = std::array::from_fn(|c| {
            let cp = &self.model.corners[c];
            let rate = self.model.brakes.wheel_max_torque_nm(cp.front) * self.inputs.brake / (band * cp.wheel_inertia);
            near[c] && rate * h > EXPLICIT_LIMIT
        });
        let contact_rate = self.model.corners.iter().map(|cp| {
            cp.rolling_radius * cp.rolling_radius * self.model.tire.low_speed_damping_s_per_m * 2.0 * cp.static_tire_load / cp.wheel_inertia
        });
        let implicit_contact = contact_rate.fold(0.0, f64::max) * h > EXPLICIT_LIMIT
            && match aux_here {
                Some(aux) => self.model.contact_damping_acts_in(aux),
                None => self.model.contact_damping_acts(&self.state),
            };
        StiffTerms { implicit_brakes, implicit_contact }
    }

    /// The braked wheels that can reach their fade band within a step of `h`.
    fn brakes_near_band(&self, h: f64) -> [bool; 4] {
        let band = self.model.brakes.smoothing_rad_s;
        std::array::from_fn(|c| {
            let cp = &self.model.corners[c];
            let reach = (self.model.brakes.wheel_max_torque_nm(cp.front) + cp.rolling_radius * self.model.tire.mu_x * 2.0 * cp.static_tire_load)
                / cp.wheel_inertia
                * h;
            self.inputs.brake != 0.0 && self.state[NQ + ispin(c)].abs() <= band + reach
        })
    }

    /// The brakes' backward-Euler sub-step (see [`Plant::stiff_substep`]).
    fn brake_impulses(&mut self, f: &Factored, split: &StiffTerms, tau: f64) {
        let band = self.model.brakes.smoothing_rad_s;
        let mut cols = [VecQ::zeros(); 4];
        for (c, col) in cols.iter_mut().enumerate() {
            let mut e = VecQ::zeros();
            e[ispin(c)] = 1.0;
            *col = f.solve(&e);
        }
        let w0: [f64; 4] = std::array::from_fn(|c| self.state[NQ + ispin(c)]);
        let k: [f64; 4] = std::array::from_fn(|c| {
            if split.implicit_brakes[c] {
                powertrain::brake_torque_magnitude(&self.model.brakes, self.model.corners[c].front, self.inputs.brake, self.state[ikappa(c)])
            } else {
                0.0
            }
        });
        let mut p = [0.0; 4];
        for _ in 0..64 {
            let mut change: f64 = 0.0;
            for c in 0..4 {
                let a = w0[c] + (0..4).filter(|&d| d != c).map(|d| cols[d][ispin(c)] * p[d]).sum::<f64>();
                let gk = tau * cols[c][ispin(c)] * k[c];
                let w = if a.abs() >= band + gk { a - gk * a.signum() } else { a / (1.0 + gk / band) };
                let pc = -tau * k[c] * powertrain::smooth_sign(w, band);
                change = change.max((pc - p[c]).abs());
                p[c] = pc;
            }
            if change <= 1e-14 * p.iter().fold(0.0, |m: f64, x| m.max(x.abs())) {
                break;
            }
        }
        for (c, col) in cols.iter().enumerate() {
            for i in 0..NQ {
                self.state[NQ + i] += col[i] * p[c];
            }
        }
        let work: f64 = (0..4).map(|c| p[c] * 0.5 * (w0[c] + self.state[NQ + ispin(c)])).sum();
        self.state[ien(E_BRAKES)] -= work;
    }

    /// The sample of the current state. Energy, eq. (26) for the plant:
    /// E_err = (engine + link port) - (every named loss) - (E_sys - E_sys(0)),
    /// E_sys = kinetic + gravitational + spring energy from the state.
    fn compute_output(&self) -> (PlantOutput, Aux, Option<StateEval>) {
        let s = &self.state;
        let mut aux = Aux::default();
        let base = self.model.assemble_state(s, StiffTerms::INCLUDED.implicit_contact, &mut aux);
        let mut a = base.clone();
        self.model.add_inputs(s, &self.inputs, StiffTerms::INCLUDED.implicit_brakes, &mut a);
        let locked = locked(&self.inputs.links);
        let factor = a.mass.factor(locked);
        let acc = solve_or_nan(factor.as_ref(), &a.rhs);
        let pose = Pose::new([s[IROLL], s[IPITCH], s[IYAW]], [s[NQ + IROLL], s[NQ + IPITCH], s[NQ + IYAW]]);
        let x = Vector3::new(s[0], s[1], s[2]);
        let xd = Vector3::new(s[NQ], s[NQ + 1], s[NQ + 2]);
        let (sy, cy) = s[IYAW].sin_cos();
        let speed = xd[0] * cy + xd[1] * sy;
        let ex = pose.r.column(0).into_owned();
        let ax = ex.dot(&Vector3::new(acc[0], acc[1], acc[2]));
        let clearance = self.clearance_points.map(|p| (x + pose.r * Vector3::new(p[0], p[1], p[2]))[2]);
        let (roll, pitch) = (s[IROLL], s[IPITCH]);
        let (wp, wy) = (s[NQ + IPITCH], s[NQ + IYAW]);
        let pitch_rate_body = wp * roll.cos() + wy * pitch.cos() * roll.sin();
        let mut corners = [CornerOutput::default(); 4];
        for c in Corner::ALL {
            let i = c as usize;
            let ca = &aux.corners[i];
            corners[i] = CornerOutput {
                link_angle_rad: s[ilink(i)],
                link_speed_rad_s: s[NQ + ilink(i)],
                link_accel_rad_s2: acc[ilink(i)],
                strut_force_n: ca.strut_force,
                strut_length_m: ca.strut_length,
                tire_load_n: ca.tire_load,
                wishbone_angle_rad: s[ith(i)],
                wheel_speed_rad_s: s[NQ + ispin(i)],
                tire_fx_n: ca.fx,
                installation_ratio: ca.installation_ratio,
                link_port_work_j: self.port_work[i],
            };
        }
        let e = |k: usize| s[ien(k)];
        let port: f64 = self.port_work.iter().sum();
        let energy_in = e(E_ENGINE) + port;
        let energy_out =
            e(E_AERO) + e(E_SLIP) + e(E_ROLLING) + e(E_DAMPER) + e(E_TIRE_DAMPING) + e(E_DIFF) + e(E_BRAKES) + e(E_LINK_FRICTION) + self.lock_loss;
        let gravitational = aux.potential_gravity - self.pe0;
        let e_sys = aux.kinetic + gravitational + aux.spring;
        let output = PlantOutput {
            step: self.step,
            t_s: self.step as f64 * self.dt,
            chassis: ChassisState {
                speed_mps: speed,
                speed_ref_mps: self.maneuver.reference(self.step as f64 * self.dt).speed_mps,
                ax_mps2: ax,
                pitch_rad: -pitch,
                pitch_rate_rad_s: -pitch_rate_body,
                roll_rad: roll,
                heave_m: s[IZ] - self.z0,
                clearance_front_m: clearance[0],
                clearance_front_axle_m: clearance[1],
                clearance_rear_axle_m: clearance[2],
                clearance_rear_m: clearance[3],
                throttle: self.pedals.throttle,
                brake: self.pedals.brake,
            },
            corners,
            energy: PlantEnergy {
                engine_in_j: e(E_ENGINE),
                link_port_in_j: port,
                aero_out_j: e(E_AERO),
                tire_slip_out_j: e(E_SLIP),
                strut_damper_out_j: e(E_DAMPER),
                tire_radial_damping_out_j: e(E_TIRE_DAMPING),
                differential_out_j: e(E_DIFF),
                brakes_out_j: e(E_BRAKES),
                unpowered_link_friction_out_j: e(E_LINK_FRICTION),
                tire_rolling_out_j: e(E_ROLLING),
                link_lock_out_j: self.lock_loss,
                kinetic_j: aux.kinetic,
                gravitational_j: gravitational,
                spring_j: aux.spring,
                error_j: energy_in - energy_out - (e_sys - self.e_sys0),
            },
        };
        (output, aux, Some(StateEval { state: *s, locked, assembly: base, factor }))
    }
}

/// Builds the equations' parameters from the preset: static corner loads
/// from Table I's weight distribution, wheel-centre heights from the tire
/// deflection, the sprung centre of mass from the total one, and each
/// strut's preload from the corner's static balance (eq. 18).
/// Returns the model, the sprung centre-of-mass height and the clearance points.
fn build_model(preset: &Preset) -> Result<(Model, f64, [[f64; 3]; 4]), PlantError> {
    let veh = &preset.vehicle;
    let act = &preset.actuator;
    let g = veh.gravity_mps2;
    let m = veh.total_mass_kg;
    let ms = veh.sprung_mass_kg;
    let wb = veh.wheelbase_m;
    let fw = veh.front_weight_fraction;
    let k_t = veh.tire.radial_stiffness_n_per_m;
    let axles = [&veh.front, &veh.rear];
    let loads = [fw * m * g / 2.0, (1.0 - fw) * m * g / 2.0];
    let z_hub = [axles[0].tire_radius_m - loads[0] / k_t, axles[1].tire_radius_m - loads[1] / k_t];
    let h_s = (m * veh.com_height_m - 2.0 * axles[0].unsprung_mass_kg * z_hub[0] - 2.0 * axles[1].unsprung_mass_kg * z_hub[1]) / ms;
    // Sprung centre of mass behind the front axle.
    let a_s = ((1.0 - fw) * m * wb - 2.0 * axles[1].unsprung_mass_kg * wb) / ms;
    let x_axle = [a_s, a_s - wb];
    let links = [act.link_length_front_m, act.link_length_rear_m];
    let keys = ["link_length_front_mm", "link_length_rear_mm"];
    let mut corners = Vec::with_capacity(4);
    for c in Corner::ALL {
        let ax = if c.is_front() { 0 } else { 1 };
        let axle = axles[ax];
        let geo = CornerGeometry::new(axle, links[ax]);
        let eg = axle.strut_eye_to_link_pivot();
        if links[ax] >= 0.5 * eg {
            return Err(PlantError::Geometry {
                corner: c.name(),
                key: keys[ax],
                message: format!(
                    "link of {:.1} mm is too long for a strut of {:.1} mm from lower eye to link pivot (at most half of it)",
                    links[ax] * 1e3,
                    eg * 1e3
                ),
            });
        }
        let (_, dh, _) = geo.hub_derivatives(geo.th_lw_se);
        let dl = geo.dl_dth_lw(geo.th_lw_se, geo.th_sl_se);
        if dl.abs() < 1e-6 || dh[1].abs() < 1e-6 {
            return Err(PlantError::Geometry {
                corner: c.name(),
                key: "hardpoints",
                message: "the strut does not compress with wheel travel".into(),
            });
        }
        // Eq. (18): F_SD_se from the virtual work of the corner, with the
        // tire load pushing the wheel up and the unsprung weight pulling it
        // down (the paper's "+ m_u g" takes F_tz as the road's load).
        let f_sd = -(loads[ax] - axle.unsprung_mass_kg * g) * dh[1] / dl;
        let l_se = geo.strut_length(geo.th_lw_se, geo.th_sl_se);
        let k = axle.spring_stiffness_n_per_m;
        let hub_height_se = geo.hub(geo.th_lw_se)[1];
        let hub_table = HubTable::new(&geo);
        corners.push(CornerParams {
            geo,
            front: c.is_front(),
            side: if c.is_left() { 1.0 } else { -1.0 },
            x_axle: x_axle[ax],
            z_hub0: z_hub[ax] - h_s,
            hub_height_se,
            hub_table,
            tan_side: axle.side_view_angle_rad.tan(),
            unsprung_mass: axle.unsprung_mass_kg,
            tire_radius: axle.tire_radius_m,
            rolling_radius: axle.rolling_radius_m,
            wheel_inertia: axle.wheel_inertia_kg_m2,
            spring_k: k,
            damper_c: axle.damper_ns_per_m,
            strut_free_length: l_se + f_sd / k,
            static_tire_load: loads[ax],
        });
    }
    let corners: [CornerParams; 4] = corners.try_into().map_err(|_| PlantError::Internal("four corners".into()))?;
    // Principal inertias of a physical body: each at most the sum of the
    // other two (the second moments about the axes are then not negative).
    let (ix, iy, iz) = (veh.roll_inertia_kg_m2, veh.pitch_inertia_kg_m2, veh.yaw_inertia_kg_m2);
    for (key, i, a, b) in [("roll_inertia_kg_m2", ix, iy, iz), ("pitch_inertia_kg_m2", iy, ix, iz), ("yaw_inertia_kg_m2", iz, ix, iy)] {
        if !(i > 0.0 && i <= a + b) {
            return Err(PlantError::Geometry {
                corner: "chassis",
                key,
                message: format!("{i} kg m^2 is not a principal inertia of a body whose other two are {a} and {b} kg m^2 (it must be positive and at most their sum)"),
            });
        }
    }
    let cl = &veh.clearance;
    let clearance_points = [
        [x_axle[0] + cl.front_overhang_m, 0.0, cl.front_end_m - h_s],
        [x_axle[0], 0.0, cl.front_axle_m - h_s],
        [x_axle[1], 0.0, cl.rear_axle_m - h_s],
        [x_axle[1] - cl.rear_overhang_m, 0.0, cl.rear_end_m - h_s],
    ];
    let g_ratio = act.gear_ratio;
    let model = Model {
        corners,
        sprung_mass: ms,
        sprung_inertia: Vector3::new(ix, iy, iz),
        gravity: g,
        tire: veh.tire.clone(),
        tire_k: k_t,
        tire_c: veh.tire.radial_damping_ns_per_m,
        aero: veh.aero.clone(),
        powertrain: veh.powertrain.clone(),
        brakes: veh.brakes.clone(),
        antiroll: [veh.front.antiroll_n_per_m, veh.rear.antiroll_n_per_m],
        drag_point: [0.0, 0.0, veh.aero.drag_height_m - h_s],
        downforce_points: [[x_axle[0], 0.0, z_hub[0] - h_s], [x_axle[1], 0.0, z_hub[1] - h_s]],
        link_inertia: act.link_inertia_kgm2 + (act.rotor_inertia_kgm2 + act.gearbox_inertia_kgm2) * g_ratio * g_ratio,
        gear_ratio: g_ratio,
        safe_state: SafeCircuit::from_actuator(act),
        carrier_inertia: veh.powertrain.carrier_inertia_kg_m2,
    };
    Ok((model, h_s, clearance_points))
}

const NU: usize = 12;

/// The state for equilibrium unknowns `x` = [z, roll, pitch, th_LW x4,
/// kappa x4, throttle] at forward speed `v0`.
fn equilibrium_state(model: &Model, x: &SVector<f64, NU>, v0: f64) -> State {
    let mut s = State::zeros();
    s[IZ] = x[0];
    s[IROLL] = x[1];
    s[IPITCH] = x[2];
    s[NQ + IX] = v0;
    for c in 0..4 {
        s[ith(c)] = x[3 + c];
        s[ikappa(c)] = x[7 + c];
        s[NQ + ispin(c)] = v0 * (1.0 + x[7 + c]) / model.corners[c].rolling_radius;
    }
    s
}

fn equilibrium_residual(model: &Model, x: &SVector<f64, NU>, v0: f64) -> SVector<f64, NU> {
    let s = equilibrium_state(model, x, v0);
    let u = Inputs { throttle: x[11], brake: 0.0, links: ALL_LOCKED };
    let mut aux = Aux::default();
    let a = model.assemble(&s, &u, StiffTerms::INCLUDED, &mut aux);
    let idx = [IZ, IROLL, IPITCH, ith(0), ith(1), ith(2), ith(3), ispin(0), ispin(1), ispin(2), ispin(3), IX];
    SVector::<f64, NU>::from_fn(|i, _| a.rhs[idx[i]])
}

/// Static equilibrium at forward speed `v0`: all accelerations zero, the
/// drive balancing drag and rolling resistance, the slips steady.
/// Returns the state and the throttle.
fn equilibrium(model: &Model, z_cg: f64, v0: f64) -> Result<(State, f64), PlantError> {
    let mut x = SVector::<f64, NU>::zeros();
    x[0] = z_cg;
    for c in 0..4 {
        x[3 + c] = model.corners[c].geo.th_lw_se;
        let fz = model.corners[c].static_tire_load;
        x[7 + c] = if model.corners[c].front { 0.0 } else { tire::steady_kappa(&model.tire, 0.0, fz) };
    }
    let scale = model.sprung_mass * model.gravity;
    let mut res = equilibrium_residual(model, &x, v0);
    for _ in 0..50 {
        if res.norm() < 1e-9 * scale {
            break;
        }
        let mut jac = SMatrix::<f64, NU, NU>::zeros();
        for j in 0..NU {
            let h = if j == 11 { 1e-7 } else { 1e-8 };
            let mut xp = x;
            xp[j] += h;
            let mut xm = x;
            xm[j] -= h;
            let col = (equilibrium_residual(model, &xp, v0) - equilibrium_residual(model, &xm, v0)) / (2.0 * h);
            jac.set_column(j, &col);
        }
        let dx = jac.lu().solve(&res).ok_or_else(|| PlantError::Equilibrium { speed_mps: v0, message: "singular Jacobian".into() })?;
        x -= dx;
        res = equilibrium_residual(model, &x, v0);
    }
    // NaN-safe: a NaN residual is not converged.
    let converged = res.norm() < 1e-6 * scale;
    if !converged || !(-1e-9..=1.0).contains(&x[11]) {
        return Err(PlantError::Equilibrium {
            speed_mps: v0,
            message: format!("no equilibrium: residual {:.3e} N, throttle {:.3}", res.norm(), x[11]),
        });
    }
    Ok((equilibrium_state(model, &x, v0), x[11].max(0.0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn brake_pressure_lag_is_the_exact_first_order_response() {
        let (tau, dt) = (0.1, 1e-3);
        let decay = brake_decay(tau, dt);
        let mut b = 0.0;
        for _ in 0..100 {
            b = brake_pressure_step(b, 0.6, decay);
        }
        // After one time constant: 63.2 % of the step.
        assert!((b - 0.6 * (1.0 - (-1.0f64).exp())).abs() < 1e-12, "{b}");
        // tau = 0: the brake follows the pedal at once.
        assert_eq!(brake_pressure_step(0.0, 0.6, brake_decay(0.0, dt)), 0.6);
    }

    /// A plant thrown into 3-D motion (roll, yaw, sideslip, heave, pitch,
    /// wheel hop, spinning wheels and links): the books must still close to
    /// truncation error, which checks every velocity-product term.
    #[test]
    fn energy_books_close_in_three_dimensional_motion() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let preset = Preset::load(&root.join("config/presets/sports-car")).unwrap();
        let m = Maneuver::load(&root.join("config/maneuvers/m2.toml")).unwrap();
        let mut plant = Plant::new(&preset, &m).unwrap();
        // A fine step: this checks the model's terms, not the integrator.
        plant.substeps = 10;
        let kick = [(1, 0.8), (2, 0.2), (IROLL, 0.6), (IPITCH, -0.3), (IYAW, 0.4), (ith(0), 1.0), (ith(3), -1.0), (ilink(1), 3.0), (ilink(2), -2.0)];
        for (i, w) in kick {
            plant.state[NQ + i] += w;
        }
        let mut aux = Aux::default();
        let _ = plant.model.assemble(&plant.state, &plant.inputs, StiffTerms::INCLUDED, &mut aux);
        plant.e_sys0 = aux.kinetic + aux.spring + aux.potential_gravity - plant.pe0;
        let input = PlantInput { links: [LinkDrive::Torque(5.0), LinkDrive::Unpowered, LinkDrive::Torque(-5.0), LinkDrive::Locked] };
        let mut max: f64 = 0.0;
        let mut max_roll: f64 = 0.0;
        for _ in 0..2000 {
            let o = plant.step(&input);
            max = max.max(o.energy.error_j.abs());
            max_roll = max_roll.max(o.chassis.roll_rad.abs());
        }
        assert!(max_roll > 0.01, "the car rolls: {max_roll}");
        assert!(max < 1e-3, "max |E_err| {max} J");
    }
}
