//! The schedule of a run: faults in simulated time, the links at the start,
//! and the reference line with the rule that gives a drive its reference.

use savgs_config::Suspension;
use savgs_ipc_types::{ReferenceSample, SenderId};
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

/// Where a drive's reference for step k comes from ([`drive_reference`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReferenceChoice {
    /// This reference [rad] (0 before the delay line has filled).
    Use(f64),
    /// The reference computed from this plant step is valid but not yet
    /// in: it was published before the plant sample, so a process waits
    /// for it (up to a deadline); in process it is never late, so absent
    /// means lost.
    Await(u64),
    /// No valid reference: the drive ramps to rotation 0.
    Lost,
}

/// A drive's reference for step `k` (corner `corner`), given the plant's
/// flag `valid` (its sample's `reference_valid`): with no delay the
/// reference of step k itself, computed within the step; with a delay d
/// the rule of [`ReferenceLine::reference_for`].
pub fn drive_reference(line: &ReferenceLine, k: u64, corner: usize, valid: bool) -> ReferenceChoice {
    if line.delay() == 0 {
        return match line.get(k) {
            Some(r) => ReferenceChoice::Use(r.reference_rad[corner]),
            None => ReferenceChoice::Await(k),
        };
    }
    match (line.reference_for(k, corner, valid), line.source_step(k)) {
        (Some(r), _) => ReferenceChoice::Use(r),
        (None, Some(j)) if valid => ReferenceChoice::Await(j),
        (None, _) => ReferenceChoice::Lost,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference(step: u64, rad: f64) -> ReferenceSample {
        let mut r = ReferenceSample::default();
        r.header.step = step;
        r.reference_rad = [rad, rad + 1.0, rad + 2.0, rad + 3.0];
        r
    }

    #[test]
    fn a_delayed_reference_is_zero_before_the_line_fills_then_that_of_step_k_minus_d() {
        let mut line = ReferenceLine::new(2);
        assert_eq!(drive_reference(&line, 0, 1, true), ReferenceChoice::Use(0.0));
        assert_eq!(drive_reference(&line, 1, 1, true), ReferenceChoice::Use(0.0));
        // Step 2 uses step 0's reference, which is not in yet: wait for it.
        assert_eq!(drive_reference(&line, 2, 1, true), ReferenceChoice::Await(0));
        line.push(reference(0, 0.5));
        assert_eq!(drive_reference(&line, 2, 1, true), ReferenceChoice::Use(1.5));
        // The plant declared step 0's reference lost: not used even if held.
        assert_eq!(drive_reference(&line, 2, 1, false), ReferenceChoice::Lost);
    }

    #[test]
    fn without_delay_the_reference_of_the_step_itself_is_awaited() {
        let mut line = ReferenceLine::new(0);
        assert_eq!(drive_reference(&line, 7, 3, true), ReferenceChoice::Await(7));
        line.push(reference(7, 0.25));
        assert_eq!(drive_reference(&line, 7, 3, true), ReferenceChoice::Use(3.25));
    }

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
