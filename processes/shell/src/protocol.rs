//! The pieces of the exchange that decide simulated values, shared by the
//! process loops and the in-process runner so that both compute the same
//! numbers: how a link is driven, which reference a drive uses for a step,
//! and the actor interfaces the loops drive (with their benchmark-only null
//! models). A link command is the plant's own [`LinkDrive`]; it becomes the
//! sample's `link_drive` code only where the sample is written
//! ([`crate::convert::plant::link_code`]).

use crate::convert::plant::link_code;
use savgs_config::Suspension;
use savgs_ipc_types::{DrivePeriod, DriveSample, PlantSample, ReferenceSample, SenderId};
use savgs_plant::LinkDrive;

/// A fault scheduled in simulated time (lock-step `savgs fault
/// --restart-after`, and its in-process replay): `target` answers up to
/// `last_answer_step`; it is silent (a drive's corner unpowered, or no
/// valid reference) from the next step on, and its next incarnation serves
/// from `rejoin_step` (None: never again). The plant holds the exchange in
/// wall-clock time, costing no simulated time, until the target is gone
/// after its last answer and until the next incarnation is ready at the
/// rejoin step, so that the schedule never depends on how long the kill or
/// the restart took.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SimFault {
    /// A drive or the supervisor.
    pub target: SenderId,
    pub last_answer_step: u64,
    /// > last_answer_step + 1 (at least one silent step).
    pub rejoin_step: Option<u64>,
}

impl SimFault {
    /// True at the steps the target does not serve.
    pub fn silent(&self, k: u64) -> bool {
        k > self.last_answer_step && self.rejoin_step.is_none_or(|j| k < j)
    }

    /// The command-line form: `TARGET:LAST:REJOIN`, TARGET one of fl fr rl
    /// rr supervisor, REJOIN a step or `none`.
    pub fn to_arg(&self) -> String {
        let target = match self.target.corner_index() {
            Some(c) => savgs_config::Corner::ALL[c].name().to_ascii_lowercase(),
            None => "supervisor".into(),
        };
        let rejoin = self.rejoin_step.map_or("none".to_string(), |j| j.to_string());
        format!("{target}:{}:{rejoin}", self.last_answer_step)
    }

    /// The inverse of [`SimFault::to_arg`].
    pub fn parse(s: &str) -> Result<SimFault, String> {
        let parts: Vec<&str> = s.split(':').collect();
        let [target, last, rejoin] = parts[..] else {
            return Err(format!("`{s}`: expected TARGET:LAST_ANSWER_STEP:REJOIN_STEP (e.g. fl:10500:10601 or rl:3000:none)"));
        };
        let target = if target.eq_ignore_ascii_case("supervisor") {
            SenderId::Supervisor
        } else {
            savgs_config::Corner::parse(target)
                .and_then(|c| SenderId::drive(c as usize))
                .ok_or_else(|| format!("`{s}`: target `{target}` is not fl, fr, rl, rr or supervisor"))?
        };
        let last: u64 = last.parse().map_err(|_| format!("`{s}`: `{last}` is not a step"))?;
        let rejoin_step = match rejoin {
            "none" => None,
            j => Some(j.parse::<u64>().map_err(|_| format!("`{s}`: `{j}` is not a step or `none`"))?),
        };
        if rejoin_step.is_some_and(|j| j < last + 2) {
            return Err(format!("`{s}`: the rejoin step must come at least two steps after the last answer (one silent step)"));
        }
        Ok(SimFault { target, last_answer_step: last, rejoin_step })
    }
}

/// The links at the start: Locked for the passive car, else a zero torque
/// (no period has been driven yet). This is what PlantSample(0) records.
pub fn initial_links(case: Suspension) -> [LinkDrive; 4] {
    if case.is_active() {
        [LinkDrive::Torque(0.0); 4]
    } else {
        [LinkDrive::Locked; 4]
    }
}

/// Steps kept by a [`ReferenceLine`] (>= supervisor_delay_steps + 1, whose
/// config maximum is 100).
pub const REFERENCE_RING: usize = 128;

/// The references the supervisor produced, by plant step, and the rule that
/// gives a drive its reference for step k: the reference of step k - d
/// (d = `supervisor_delay_steps`), `Some(0.0)` for k < d, `None` if that
/// reference was lost (the drive then ramps to 0).
#[derive(Debug, Clone)]
pub struct ReferenceLine {
    delay: u64,
    ring: [Option<ReferenceSample>; REFERENCE_RING],
}

impl ReferenceLine {
    pub fn new(delay_steps: u32) -> ReferenceLine {
        assert!((delay_steps as usize) < REFERENCE_RING, "supervisor_delay_steps must be < {REFERENCE_RING}");
        ReferenceLine { delay: delay_steps as u64, ring: [None; REFERENCE_RING] }
    }

    pub fn delay(&self) -> u64 {
        self.delay
    }

    /// Records the supervisor's sample (its `header.step` is the plant step it
    /// was computed from).
    pub fn push(&mut self, sample: ReferenceSample) {
        self.ring[(sample.header.step % REFERENCE_RING as u64) as usize] = Some(sample);
    }

    /// The sample computed from plant step `step`, if still held.
    pub fn get(&self, step: u64) -> Option<&ReferenceSample> {
        self.ring[(step % REFERENCE_RING as u64) as usize].as_ref().filter(|s| s.header.step == step)
    }

    /// The plant step whose reference a drive uses at step `k`, or None for
    /// k < d (the initial reference 0).
    pub fn source_step(&self, k: u64) -> Option<u64> {
        k.checked_sub(self.delay)
    }

    /// The reference of `corner` for step `k`; `valid` is false when the
    /// reference of step k - d was declared lost (then None whatever is held).
    pub fn reference_for(&self, k: u64, corner: usize, valid: bool) -> Option<f64> {
        match self.source_step(k) {
            None => Some(0.0),
            Some(_) if !valid => None,
            Some(j) => self.get(j).map(|s| s.reference_rad[corner]),
        }
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    fn refsample(step: u64) -> ReferenceSample {
        let mut s = ReferenceSample::default();
        s.header.step = step;
        s.reference_rad = [step as f64, 1.0, 2.0, 3.0];
        s
    }

    #[test]
    fn reference_line_delays_and_loses() {
        let mut line = ReferenceLine::new(1);
        assert_eq!(line.reference_for(0, 0, true), Some(0.0));
        line.push(refsample(0));
        assert_eq!(line.reference_for(1, 0, true), Some(0.0));
        assert_eq!(line.reference_for(1, 3, true), Some(3.0));
        assert_eq!(line.reference_for(1, 3, false), None);
        assert_eq!(line.reference_for(2, 0, true), None, "step 1 never arrived");
        line.push(refsample(1 + REFERENCE_RING as u64));
        assert_eq!(line.get(1), None, "an overwritten slot is not step 1");
        let line0 = ReferenceLine::new(0);
        assert_eq!(line0.source_step(0), Some(0));
    }

    #[test]
    fn sim_fault_round_trips_and_knows_its_silent_steps() {
        for f in [
            SimFault { target: SenderId::DriveRL, last_answer_step: 10500, rejoin_step: Some(10601) },
            SimFault { target: SenderId::Supervisor, last_answer_step: 7, rejoin_step: None },
        ] {
            assert_eq!(SimFault::parse(&f.to_arg()), Ok(f));
        }
        let f = SimFault::parse("fl:10:13").expect("valid");
        assert_eq!((10..=14).map(|k| f.silent(k)).collect::<Vec<_>>(), [false, true, true, false, false]);
        assert!(SimFault::parse("fl:10:11").is_err(), "no silent step");
        assert!(SimFault::parse("plant:10:none").is_err());
        assert!(SimFault::parse("fl:10").is_err());
    }
}
