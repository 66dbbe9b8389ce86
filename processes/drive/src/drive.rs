//! One actuator unit: the reference shaper and Sat A, loop B, the limits
//! of Fig. 11, loops C1/C2, the bridge, the PMSM and the gearbox, stepped
//! once per actuator period with the electrical model in substeps.
//!
//! The mechanical port. The rotor's and gearbox's inertias are not in the
//! drive: the plant carries them, reflected through G^2, on the link degree
//! of freedom. The drive's mechanical output is T_lss = eta_gbx^M G T_out
//! (eqs. 5b, 6) and its rotor speed is w_r = G w_link, with w_link
//! extrapolated linearly over the period from the plant's link speed and
//! acceleration at the period start. The drive reports the mean T_lss of the
//! period, which the plant holds over it, and books as link work the
//! integral of T_lss w_link(extrapolated).

use crate::bridge::{modulation_circle, Bridge};
use crate::energy::{Ledger, Powers};
use crate::gearbox::Gearbox;
use crate::io::{limit, DriveInput, DriveOutput, DrivePeriod, LimitFlags};
use crate::limits::{self, CurrentBounds, Envelope, Limits};
use crate::pid::{CurrentPi, PositionPid};
use crate::pmsm::{Currents, Pmsm};
use crate::reference::ReferenceShaper;
use savgs_config::{Corner, Preset};

/// The most electrical substeps in one actuator period.
pub const MAX_SUBSTEPS: usize = 256;

/// Why a drive could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriveError {
    /// The current-loop rate (actuator.toml) is not an integer multiple,
    /// 1 to MAX_SUBSTEPS, of the actuator rate (sim.toml).
    #[error(
        "current_loop_rate_khz = {} kHz is not an integer multiple (1..={MAX_SUBSTEPS}) of actuator_rate_hz = {actuator_rate_hz} Hz",
        current_loop_rate_hz * 1e-3
    )]
    SubstepRatio { current_loop_rate_hz: f64, actuator_rate_hz: f64 },
    /// The link angle the drive starts from is not a finite number.
    #[error("initial link angle {0} rad is not finite")]
    InitialAngle(f64),
}

/// The electrical state at one substep (telemetry for current-loop studies).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SubstepSample {
    /// Magnetizing currents at the end of the substep [A].
    pub i_dm_a: f64,
    pub i_qm_a: f64,
    /// Terminal currents at the substep's midpoint [A].
    pub i_d_a: f64,
    pub i_q_a: f64,
    /// Voltages applied over the substep [V].
    pub v_d_v: f64,
    pub v_q_v: f64,
    /// Square of the modulation index over the substep (24): the loop
    /// takes a square root only where the index is reported.
    pub modulation_squared: f64,
    /// V_max of (25) over the substep [V].
    pub v_max_v: f64,
    /// DC bus power at the midpoint [W].
    pub dc_power_w: f64,
    /// Link torque at the midpoint [N m].
    pub link_torque_nm: f64,
}

/// What one period carries from its start through its substeps to its end.
#[derive(Debug, Clone, Copy)]
struct Period {
    w0: f64,
    acc: f64,
    w_r1: f64,
    env: Envelope,
    bounds: CurrentBounds,
    reference_used: f64,
    i_dm_ref: f64,
    i_qm_ref: f64,
    flags: u32,
    /// Sum of the substeps' link torques [N m].
    torque_sum: f64,
    m2_max: f64,
    /// v_d, v_q, m^2, di_dm/dt, di_qm/dt and K_e of the last substep.
    last: (f64, f64, f64, f64, f64, f64),
}

#[derive(Debug, Clone, Copy)]
enum Command {
    Position(f64),
    Current { i_dm: f64, i_qm: f64 },
}

/// One SAVGS actuator unit (paper Fig. 11).
#[derive(Debug, Clone)]
pub struct Drive {
    corner: Corner,
    pmsm: Pmsm,
    gbx: Gearbox,
    bridge: Bridge,
    limits: Limits,
    b: PositionPid,
    c1: CurrentPi,
    c2: CurrentPi,
    reference: ReferenceShaper,
    x: Currents,
    /// Terminal q current of the last substep, the "measured" |i_q| of (25).
    i_q_meas: f64,
    /// Whether the bridge drew power in the last substep (for (25)).
    drawing: bool,
    dt: f64,
    substeps: usize,
    h: f64,
    ledger: Ledger,
    trace: [SubstepSample; MAX_SUBSTEPS],
    /// Link inertia with the rotor and gearbox reflected [kg m^2], as the
    /// plant integrates it.
    j_link_eff: f64,
    /// The mean link torque of the last period [N m], for the load estimate.
    last_link_torque: f64,
}

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

impl Drive {
    /// A drive for one corner, integrators at zero, reference shaper
    /// starting from `initial_link_angle_rad` (bumpless start/restart: the
    /// tracked reference ramps from the measured angle to the supervisor's
    /// reference at preset.sim.reference_ramp_rad_per_s).
    pub fn new(preset: &Preset, corner: Corner, initial_link_angle_rad: f64) -> Result<Drive, DriveError> {
        let a = &preset.actuator;
        let ratio = a.current_loop_rate_hz / preset.sim.actuator_rate_hz;
        let n = ratio.round();
        if (ratio - n).abs() > 1e-9 * ratio || n < 1.0 || n > MAX_SUBSTEPS as f64 {
            return Err(DriveError::SubstepRatio { current_loop_rate_hz: a.current_loop_rate_hz, actuator_rate_hz: preset.sim.actuator_rate_hz });
        }
        if !initial_link_angle_rad.is_finite() {
            return Err(DriveError::InitialAngle(initial_link_angle_rad));
        }
        let pmsm = Pmsm::from_actuator(a);
        let dt = 1.0 / preset.sim.actuator_rate_hz;
        let gbx = Gearbox::from_actuator(a);
        let mut limits = Limits::from_actuator(a);
        let g = gbx.ratio;
        let j_link_eff = a.link_inertia_kgm2 + (a.rotor_inertia_kgm2 + a.gearbox_inertia_kgm2) * g * g;
        let kt = pmsm.torque_per_amp();
        limits.discretise(dt, j_link_eff, g, kt * g * gbx.efficiency, kt * g / gbx.efficiency);
        let substeps = n as usize;
        let x = Currents::default();
        Ok(Drive {
            corner,
            pmsm,
            gbx,
            bridge: Bridge::from_actuator(a),
            limits,
            b: PositionPid::new(a.position_loop.kp, a.position_loop.ki, a.position_loop.kd),
            c1: CurrentPi::new(a.current_loop_d.kp, a.current_loop_d.ki),
            c2: CurrentPi::new(a.current_loop_q.kp, a.current_loop_q.ki),
            reference: ReferenceShaper::new(
                initial_link_angle_rad,
                preset.sim.reference_ramp_rad_per_s,
                preset.control.theta_max_rad,
                (preset.sim.reference_hold_s * preset.sim.actuator_rate_hz).round() as u32,
            ),
            x,
            i_q_meas: 0.0,
            drawing: true,
            dt,
            substeps,
            h: dt / substeps as f64,
            ledger: Ledger::new(pmsm.magnetic_energy(x)),
            trace: [SubstepSample::default(); MAX_SUBSTEPS],
            j_link_eff,
            last_link_torque: 0.0,
        })
    }

    pub fn corner(&self) -> Corner {
        self.corner
    }

    /// Electrical substeps per actuator period.
    pub fn substeps_per_period(&self) -> usize {
        self.substeps
    }

    /// The substeps of the last period, in order.
    pub fn substeps(&self) -> &[SubstepSample] {
        &self.trace[..self.substeps]
    }

    /// One actuator period of 1/preset.sim.actuator_rate_hz: position loop
    /// B once, then the current loops and the electrical model in N
    /// substeps. Returns the mean link torque for the period (held by the
    /// plant) and telemetry.
    pub fn step(&mut self, input: &DriveInput) -> DriveOutput {
        let r = self.reference.update(input.reference_rad, self.dt);
        self.period(input, Command::Position(r))
    }

    /// Current mode (commissioning and current-loop tests): one period with
    /// the magnetizing-current references given directly instead of by B
    /// and zero-d-axis control. Sat B1/B2 and g (23) still bound i_qm*; the
    /// reference shaper is not advanced.
    pub fn step_current(&mut self, input: &DriveInput, i_dm_ref_a: f64, i_qm_ref_a: f64) -> DriveOutput {
        self.period(input, Command::Current { i_dm: finite_or_zero(i_dm_ref_a), i_qm: finite_or_zero(i_qm_ref_a) })
    }

    fn period(&mut self, input: &DriveInput, cmd: Command) -> DriveOutput {
        let mut p = self.begin_period(input, cmd);
        for k in 0..self.substeps {
            self.substep(&mut p, k);
        }
        self.end_period(&p)
    }

    /// The period's part before the substeps: position loop B, Sat B1/B2,
    /// the speed-limit feedback (23); the i_qm* the current loops track.
    fn begin_period(&mut self, input: &DriveInput, cmd: Command) -> Period {
        let (dt, g) = (self.dt, self.gbx.ratio);
        let w0 = finite_or_zero(input.link_speed_rad_s);
        let acc = finite_or_zero(input.link_accel_rad_s2);
        let (w_r0, w_r1) = (g * w0, g * (w0 + acc * dt));
        let mut flags = 0u32;

        // Sat B1 (22a) and Sat B2 (22b), blended by |a_x|; Sat B2 aims
        // inside its guard band (the rated env.t_lss_max is reported).
        let env = self.limits.envelope(input.envelope, input.ax_mps2);
        let bounds = limits::bounds(&self.pmsm, &self.gbx, self.limits.guarded(env), w_r0, w_r1);

        let (reference_used, i_dm_ref, i_qm1) = match cmd {
            Command::Position(r) => {
                // B; a lost angle measurement holds the position (zero error).
                let err = if input.link_angle_rad.is_finite() { r - input.link_angle_rad } else { 0.0 };
                let o = self.b.step(err, w0, bounds.lo, bounds.hi, dt);
                if o.held {
                    flags |= limit::B_WINDUP;
                }
                // Zero-d-axis control.
                (r, 0.0, o.raw)
            }
            Command::Current { i_dm, i_qm } => (self.reference.tracked(), i_dm, i_qm),
        };
        let i_qm3 = bounds.clamp(i_qm1);
        if i_qm1 > bounds.hi || i_qm1 < bounds.lo {
            let torque = if i_qm1 > bounds.hi { bounds.hi_is_torque } else { bounds.lo_is_torque };
            flags |= if torque { limit::TORQUE } else { limit::CURRENT };
        }
        // Speed-limit feedback (23), after the saturations as in Fig. 11,
        // then bounded again so that it can never push past Sat B1/B2. It
        // acts on the speed extrapolated to the period's end: one period of
        // lead against the sampling delay of the port. Which limit applies
        // (23a) depends on the mode and, in `overhauling-load` mode, on the
        // load on the link too: T_load = J_eff dw/dt - T_drive, with the
        // torque this drive held over the last period.
        let load_nm = self.j_link_eff * acc - self.last_link_torque;
        let generating = self.limits.generating_limit(w0, w_r0 * i_qm3 < 0.0, load_nm);
        let g_fb = self.limits.speed_feedback(w_r1, generating);
        if g_fb != 0.0 {
            flags |= limit::SPEED;
        }
        let i_qm_ref = bounds.clamp(i_qm3 - g_fb);

        self.ledger.begin_period();
        Period {
            w0,
            acc,
            w_r1,
            env,
            bounds,
            reference_used,
            i_dm_ref,
            i_qm_ref,
            flags,
            torque_sum: 0.0,
            m2_max: 0.0,
            last: (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        }
    }

    /// One electrical substep k of the period: C1/C2, Sat C1/C2, the
    /// PMSM (2)-(5) and the gearbox (6)-(7), with its powers booked.
    fn substep(&mut self, p: &mut Period, k: usize) {
        let (h, g) = (self.h, self.gbx.ratio);
        let (w0, acc, bounds, i_dm_ref, i_qm_ref) = (p.w0, p.acc, p.bounds, p.i_dm_ref, p.i_qm_ref);
        let w_link = w0 + acc * (k as f64 + 0.5) * h;
        let w_r = g * w_link;
        let vl = self.bridge.v_max(self.i_q_meas, self.drawing);
        if vl.power_limited {
            p.flags |= limit::POWER;
        }
        // K_e from the electromagnetic power mode at the substep start.
        let k_e = self.pmsm.back_emf_constant(self.gbx.power_mode(w_r * self.pmsm.em_torque(self.x.i_qm)));
        // C1, C2 on the sampled magnetizing currents -> m_d*, m_q*, plus
        // the speed-voltage decoupling of eq. (2) (a feedforward the
        // paper's Fig. 11 does not draw): with it the PI loops see the
        // standstill R-L plant at every speed, so their discrete
        // stability (tests/drive/current_loop.rs) holds at speed and
        // the back-EMF does not drag the current past Sat B1/B2.
        let w_e = self.pmsm.pole_pairs * w_r;
        let gw = self.pmsm.gamma * w_e;
        let ff_d = -gw * self.pmsm.l_s * self.x.i_qm * vl.inv_v_max;
        let ff_q = gw * (self.pmsm.l_s * self.x.i_dm + k_e) * vl.inv_v_max;
        let e_d = i_dm_ref - self.x.i_dm;
        let e_q = i_qm_ref - self.x.i_qm;
        // Current-limit guard: C2's gain is deliberately low (ten times
        // C1's, paper section IV-C), so after a step of i_qm* its current
        // can overshoot Sat B1/B2 for about a millisecond. Outside the
        // bounds, C1's gains (stable at this rate, same plant) act on
        // the excess and hold the current at the bound.
        let excess = if self.x.i_qm > bounds.hi {
            self.x.i_qm - bounds.hi
        } else if self.x.i_qm < bounds.lo {
            self.x.i_qm - bounds.lo
        } else {
            0.0
        };
        let guard = -self.c1.kp * excess;
        let (md_raw, mq_raw) = (self.c1.output(e_d) + ff_d, self.c2.output(e_q) + ff_q + guard);
        // Sat C1/C2: the modulation circle (24); v = V_max m (25).
        let (m_d, m_q, m2, sat) = modulation_circle(md_raw, mq_raw);
        self.c1.integrate(e_d, md_raw, sat, h);
        self.c2.integrate(e_q, mq_raw, sat, h);
        self.c2.integral -= self.c1.ki * excess * h;
        if sat {
            p.flags |= limit::VOLTAGE;
        }
        let v_max = vl.v_max;
        let (v_d, v_q) = (v_max * m_d, v_max * m_q);
        p.m2_max = p.m2_max.max(m2);
        let x0 = self.x;
        let mut mid = self.pmsm.advance(&mut self.x, v_d, v_q, w_r, k_e, h);
        let mut k_e = k_e;
        let mut stray = self.pmsm.stray_loss(mid.i_qm, w_r, k_e);
        if stray < 0.0 {
            // The torque changed sign within the substep: regenerating
            // after all, K_e = K_t (no stray loss); redo the step.
            self.x = x0;
            k_e = self.pmsm.k_t();
            mid = self.pmsm.advance(&mut self.x, v_d, v_q, w_r, k_e, h);
            stray = self.pmsm.stray_loss(mid.i_qm, w_r, k_e);
        }
        self.i_q_meas = mid.i_q;

        let t_out = self.pmsm.output_torque(mid.i_qm, w_r);
        let t_lss = self.gbx.link_torque(w_r, t_out);
        let p_bridge = Pmsm::bridge_power(v_d, v_q, mid.i_d, mid.i_q);
        let p_dc = self.bridge.dc_power(p_bridge);
        self.drawing = p_bridge >= 0.0;
        let pw = Powers {
            dc: p_dc,
            link: t_lss * w_link,
            bridge: p_dc - p_bridge,
            copper: self.pmsm.copper_loss(&mid),
            core: self.pmsm.core_loss(&mid),
            stray,
            mechanical: self.pmsm.mechanical_loss(w_r),
            gearbox: self.gbx.loss_at(w_r, t_out, t_lss),
        };
        self.ledger.add(&pw);
        p.torque_sum += t_lss;
        self.trace[k] = SubstepSample {
            i_dm_a: self.x.i_dm,
            i_qm_a: self.x.i_qm,
            i_d_a: mid.i_d,
            i_q_a: mid.i_q,
            v_d_v: v_d,
            v_q_v: v_q,
            modulation_squared: m2,
            v_max_v: v_max,
            dc_power_w: p_dc,
            link_torque_nm: t_lss,
        };
        p.last = (v_d, v_q, m2, mid.di_dm, mid.di_qm, k_e);
    }

    /// The period's part after the substeps: the books and the outputs.
    fn end_period(&mut self, p: &Period) -> DriveOutput {
        let (dt, w_r1, env, flags) = (self.dt, p.w_r1, p.env, p.flags);
        let (reference_used, i_qm_ref, m2_max) = (p.reference_used, p.i_qm_ref, p.m2_max);
        let mean = self.ledger.end_period(self.pmsm.magnetic_energy(self.x), self.h, dt);
        let (v_d, v_q, m2, di_dm, di_qm, k_e) = p.last;
        let (i_d, i_q) = self.pmsm.terminal_currents(self.x, di_dm, di_qm, w_r1, k_e);
        self.last_link_torque = p.torque_sum * self.h / dt;
        DriveOutput {
            limits: LimitFlags(flags),
            period: DrivePeriod {
                link_torque_nm: self.last_link_torque,
                reference_used_rad: reference_used,
                i_d_a: i_d,
                i_q_a: i_q,
                i_dm_a: self.x.i_dm,
                i_qm_a: self.x.i_qm,
                v_d_v: v_d,
                v_q_v: v_q,
                modulation: m2.sqrt(),
                dc_power_w: mean.dc,
                bridge_loss_w: mean.bridge,
                copper_loss_w: mean.copper,
                core_loss_w: mean.core,
                stray_loss_w: mean.stray,
                mechanical_loss_w: mean.mechanical,
                gearbox_loss_w: mean.gearbox,
                rotor_speed_rad_s: w_r1,
                energy: self.ledger.energy(),
                modulation_max: m2_max.sqrt(),
                link_power_w: mean.link,
                i_qm_ref_a: i_qm_ref,
                current_limit_a: env.i_max,
                link_torque_limit_nm: env.t_lss_max,
            },
        }
    }
}
