//! Scenarios of the plant's exchange in simulated time: no process, no
//! shared memory, no clock. Each feeds [`PlantExchange`] what a plant
//! process would see and checks what it decides.

use savgs_config::Suspension;
use savgs_exchange::{
    late_answer_grace, AnswerWait, Gate, Gone, Hold, Nanos, PlantExchange, PlantRules, SimFault, Source, Timing, LOG_WINDOW, SUPERVISOR,
};
use savgs_ipc_types::{DriveSample, ProcessState, ReferenceSample, SenderId, StatusSample};
use savgs_plant::LinkDrive;

const MS: Nanos = 1_000_000;
const DEADLINE: Nanos = 100 * MS;
const FIRST_ANSWER: Nanos = 20_000 * MS;

fn lockstep(delay_steps: u64, faults: Vec<SimFault>) -> PlantExchange {
    PlantExchange::new(PlantRules {
        case: Suspension::SavgsOffset,
        delay_steps,
        timing: Timing::Lockstep { deadline: DEADLINE, first_answer: FIRST_ANSWER },
        faults,
    })
}

fn realtime(watchdog_periods: u64) -> PlantExchange {
    PlantExchange::new(PlantRules { case: Suspension::SavgsOffset, delay_steps: 1, timing: Timing::Realtime { watchdog_periods }, faults: vec![] })
}

fn drive(step: u64, corner: usize, incarnation: u32, torque: f64) -> DriveSample {
    let mut s = DriveSample::default();
    s.header.step = step;
    s.header.incarnation = incarnation;
    s.corner = corner as u32;
    s.period.link_torque_nm = torque;
    s
}

fn reference(step: u64, incarnation: u32) -> ReferenceSample {
    let mut s = ReferenceSample::default();
    s.header.step = step;
    s.header.incarnation = incarnation;
    s
}

fn status(sender: SenderId, incarnation: u32, state: ProcessState, last_step: u64) -> StatusSample {
    let mut s = StatusSample::default();
    s.header.sender = sender as u32;
    s.header.incarnation = incarnation;
    s.state = state as u32;
    s.last_step = last_step;
    s
}

/// Every source answers step `k` (incarnation 1, torque k + corner).
fn all_answer(x: &mut PlantExchange, k: u64, st: &mut StatusSample) {
    x.reference_sample(&reference(k, 1), st);
    for c in 0..4 {
        x.drive_sample(c, &drive(k, c, 1, (k + c as u64) as f64), st);
    }
}

#[test]
fn a_step_every_source_answered_drives_the_links_with_the_answers() {
    let mut st = StatusSample::default();
    let mut x = lockstep(1, vec![]);
    x.begin(0);
    assert_eq!(x.publish().links, [LinkDrive::Torque(0.0); 4]);
    assert_eq!(x.pending(), 0b1_1111);
    all_answer(&mut x, 0, &mut st);
    assert_eq!(x.pending(), 0);
    assert_eq!(x.end(), [LinkDrive::Torque(0.0), LinkDrive::Torque(1.0), LinkDrive::Torque(2.0), LinkDrive::Torque(3.0)]);
    x.begin(1);
    let p = x.publish();
    assert_eq!((p.drive_incarnation, p.reference_valid), ([1; 4], true));
    assert_eq!(st, StatusSample::default(), "nothing lost, nothing stale");
}

#[test]
fn a_passive_case_waits_for_no_one_and_keeps_its_links_locked() {
    let mut x = PlantExchange::new(PlantRules {
        case: Suspension::Passive,
        delay_steps: 1,
        timing: Timing::Realtime { watchdog_periods: 1 },
        faults: vec![],
    });
    let mut st = StatusSample::default();
    x.begin(0);
    assert_eq!((x.pending(), x.publish().links), (0, [LinkDrive::Locked; 4]));
    x.drive_sample(0, &drive(0, 0, 1, 5.0), &mut st);
    assert_eq!(st.stale_samples, 1, "a passive corner takes no torque");
    assert!(!x.period_end(&mut st));
    assert_eq!(x.end(), [LinkDrive::Locked; 4]);
}

#[test]
fn a_silent_drive_is_lost_at_its_deadline_and_its_corner_runs_unpowered() {
    let mut st = StatusSample::default();
    let mut x = lockstep(1, vec![]);
    x.begin(0);
    all_answer(&mut x, 0, &mut st);
    x.end();
    x.begin(1);
    let t_pub = 1_000 * MS;
    let mut w = AnswerWait::new(t_pub);
    x.reference_sample(&reference(1, 1), &mut st);
    for c in [0, 1, 3] {
        x.drive_sample(c, &drive(1, c, 1, 1.0), &mut st);
    }
    assert_eq!(x.pending(), 1 << 2);
    assert_eq!(x.earliest_deadline(&w), Some(t_pub + DEADLINE));
    // Looks every 50 ms: not overdue at 50, overdue at 100.
    w.asks(50 * MS);
    w.observe(t_pub + 50 * MS);
    assert_eq!(x.overdue(&w, t_pub + 50 * MS), 0);
    w.observe(t_pub + DEADLINE);
    let late = x.overdue(&w, t_pub + DEADLINE);
    assert_eq!(late, 1 << 2);
    x.lose(late, &mut st);
    assert_eq!((x.source(2), st.lost_drive_samples, st.lost_drive_incarnation), (Source::Lost(1), [0, 0, 1, 0], [0, 0, 1, 0]));
    assert_eq!(x.end()[2], LinkDrive::Unpowered);
    // The next step does not wait for it; its late answer to step 1 and
    // another answer of the lost incarnation are stale.
    x.begin(2);
    assert_eq!(x.publish().drive_incarnation[2], 0);
    assert_eq!(x.pending(), 0b1_1011);
    x.drive_sample(2, &drive(1, 2, 1, 9.0), &mut st);
    x.drive_sample(2, &drive(2, 2, 1, 9.0), &mut st);
    assert_eq!((st.stale_samples, x.source(2)), (2, Source::Lost(1)));
}

#[test]
fn a_drive_never_heard_from_and_lost_may_still_come_in_as_incarnation_one() {
    // Lost before its first answer (a slow start): the loss records
    // incarnation 1 for the orchestrator, but the source only excludes
    // incarnation 0, so the first incarnation's later answers count.
    let mut st = StatusSample::default();
    let mut x = lockstep(1, vec![]);
    x.begin(0);
    x.lose(1 << 3, &mut st);
    assert_eq!((x.source(3), st.lost_drive_incarnation[3]), (Source::Lost(0), 1));
    x.end();
    x.begin(1);
    x.drive_sample(3, &drive(1, 3, 1, 2.0), &mut st);
    assert_eq!((x.source(3), x.end()[3]), (Source::Active(1), LinkDrive::Torque(2.0)));
}

#[test]
fn a_stall_of_the_plant_itself_extends_the_deadlines() {
    let st = StatusSample::default();
    let mut x = lockstep(1, vec![]);
    x.begin(0);
    let mut w = AnswerWait::new(0);
    // Asked for 50 ms, back after 250 ms: 200 ms the plant did not run.
    w.asks(50 * MS);
    w.observe(250 * MS);
    assert_eq!(w.stalled(), 200 * MS);
    assert_eq!(x.overdue(&w, 250 * MS), 0, "no source lost in the plant's own stall");
    assert_eq!(x.earliest_deadline(&w), Some(300 * MS));
    // A wait that returns within the slack is no stall.
    w.asks(20 * MS);
    w.observe(250 * MS + 25 * MS);
    assert_eq!(w.stalled(), 200 * MS);
    assert_eq!(x.overdue(&w, 300 * MS), 0b1_1111);
    assert_eq!(st, StatusSample::default());
}

#[test]
fn with_no_reference_delay_a_drive_gets_twice_the_deadline() {
    let mut st = StatusSample::default();
    let mut x = lockstep(0, vec![]);
    x.begin(0);
    let w = AnswerWait::new(0);
    assert_eq!(x.overdue(&w, DEADLINE), 1 << SUPERVISOR);
    x.reference_sample(&reference(0, 1), &mut st);
    assert_eq!(x.earliest_deadline(&w), Some(2 * DEADLINE));
    // Every reference is valid without delay: the drives wait for it.
    assert!(x.publish().reference_valid);
}

#[test]
fn a_lost_supervisor_invalidates_the_delayed_reference_and_a_new_incarnation_restores_it() {
    let mut st = StatusSample::default();
    let d = 3;
    let mut x = lockstep(d, vec![]);
    for k in 0..10 {
        x.begin(k);
        // Steps before the delay filled are valid (the initial 0); step k
        // uses step k - d's reference, lost for steps 2 and 3.
        assert_eq!(x.publish().reference_valid, !(5..=6).contains(&k), "step {k}");
        for c in 0..4 {
            x.drive_sample(c, &drive(k, c, 1, 0.0), &mut st);
        }
        match k {
            2 => x.lose(1 << SUPERVISOR, &mut st),
            3 | 4 => {
                assert_eq!(x.pending(), 0, "a lost supervisor is not waited for");
                // Its old incarnation is stale; the restarted one is taken.
                x.reference_sample(&reference(k, 1), &mut st);
                if k == 4 {
                    x.reference_sample(&reference(k, 2), &mut st);
                    assert!(x.source(SUPERVISOR) == Source::Active(2));
                }
            }
            _ => x.reference_sample(&reference(k, if k > 4 { 2 } else { 1 }), &mut st),
        }
        x.end();
    }
    assert_eq!((st.lost_reference_samples, st.lost_supervisor_incarnation, st.stale_samples), (1, 1, 2));
}

#[test]
fn news_of_a_dead_process_loses_it_at_once_with_the_reported_incarnation() {
    let mut st = StatusSample::default();
    let mut x = lockstep(1, vec![]);
    x.begin(0);
    // An older incarnation's death is no news for a source already newer.
    x.drive_sample(1, &drive(0, 1, 3, 0.5), &mut st);
    assert!(!x.gone(&Gone { drives: [0, 2, 0, 0], supervisor: 0 }, &mut st));
    // Drive 0 never answered: the reported incarnation is recorded.
    assert!(x.gone(&Gone { drives: [2, 0, 0, 0], supervisor: 0 }, &mut st));
    assert_eq!((x.source(0), st.lost_drive_incarnation[0], st.lost_drive_samples[0]), (Source::Lost(2), 2, 1));
    // The same news again changes nothing.
    assert!(!x.gone(&Gone { drives: [2, 0, 0, 0], supervisor: 0 }, &mut st));
    assert!(x.gone(&Gone { drives: [0; 4], supervisor: 1 }, &mut st));
    assert_eq!(x.pending(), 0b0_1100);
}

#[test]
fn a_fault_in_simulated_time_holds_until_the_target_is_gone_then_until_its_next_incarnation_is_ready() {
    let fault = SimFault { target: SenderId::DriveRL, last_answer_step: 3, rejoin_step: Some(6) };
    let mut st = StatusSample::default();
    let mut x = lockstep(1, vec![fault]);
    let mut torque_at = Vec::new();
    for k in 0..8 {
        x.begin(k);
        match k {
            4 => {
                assert_eq!(x.hold(&fault), Some(Hold::UntilGone { slot: 2 }));
                // The orchestrator reports incarnation 1 dead.
                assert!(x.gone(&Gone { drives: [0, 0, 1, 0], supervisor: 0 }, &mut st));
                assert_eq!(x.hold(&fault), None);
            }
            6 => {
                assert_eq!(x.hold(&fault), Some(Hold::UntilReady { slot: 2, lost: 1 }));
                // The dead one's last status does not count; the new one's does.
                x.status(&status(SenderId::DriveRL, 1, ProcessState::Running, 3));
                assert!(!x.rejoin(2));
                x.status(&status(SenderId::DriveRL, 2, ProcessState::Ready, u64::MAX));
                assert!(x.rejoin(2));
                // Its first answer gets the startup timeout, the others the deadline.
                assert_eq!((x.deadline_of(2), x.deadline_of(1)), (FIRST_ANSWER, DEADLINE));
            }
            _ => assert_eq!(x.hold(&fault), None, "step {k}"),
        }
        x.reference_sample(&reference(k, 1), &mut st);
        for c in 0..4 {
            let inc = if c == 2 && k >= 6 { 2 } else { 1 };
            if !(c == 2 && fault.silent(k)) {
                x.drive_sample(c, &drive(k, c, inc, 10.0 + k as f64), &mut st);
            }
        }
        assert_eq!(x.pending(), 0, "step {k}");
        torque_at.push(x.end()[2]);
        x.begin(k + 1);
        assert_eq!(x.deadline_of(2), DEADLINE, "patience ends with the step");
    }
    let expect: Vec<LinkDrive> = (0..8).map(|k| if fault.silent(k) { LinkDrive::Unpowered } else { LinkDrive::Torque(10.0 + k as f64) }).collect();
    assert_eq!(torque_at, expect);
    assert_eq!((st.lost_drive_samples[2], st.stale_samples), (1, 0));
}

#[test]
fn a_next_incarnation_not_ready_leaves_the_target_lost() {
    let fault = SimFault { target: SenderId::Supervisor, last_answer_step: 0, rejoin_step: Some(2) };
    let mut st = StatusSample::default();
    let mut x = lockstep(1, vec![fault]);
    x.begin(1);
    assert!(x.gone(&Gone { drives: [0; 4], supervisor: 1 }, &mut st));
    x.begin(2);
    assert_eq!(x.hold(&fault), Some(Hold::UntilReady { slot: SUPERVISOR, lost: 1 }));
    // The caller's startup timeout passes with no new incarnation ready.
    assert!(!x.rejoin(SUPERVISOR));
    assert_eq!((x.source(SUPERVISOR), x.pending() & (1 << SUPERVISOR)), (Source::Lost(1), 0));
}

#[test]
fn the_logger_back_pressure_holds_the_plant_then_gives_up_until_the_logger_moves() {
    let mut st = StatusSample::default();
    let mut x = lockstep(1, vec![]);
    let k = LOG_WINDOW + 10;
    x.begin(k);
    assert_eq!(x.logger_gate(0, &mut st), Gate::Go, "no logger seen: never held");
    x.status(&status(SenderId::Logger, 1, ProcessState::Running, 5));
    assert_eq!(x.logger_gate(0, &mut st), Gate::Wait);
    assert_eq!(x.logger_gate(DEADLINE - 1, &mut st), Gate::Wait);
    assert_eq!(x.logger_gate(DEADLINE, &mut st), Gate::GaveUp);
    assert_eq!((st.logger_waits_timed_out, st.logger_stalled_incarnation), (1, 1));
    // Not waited for again while it does not move ...
    x.begin(k + 1);
    assert_eq!(x.logger_gate(0, &mut st), Gate::Go);
    // ... but once it moves, it is within the window or waited for again.
    x.status(&status(SenderId::Logger, 1, ProcessState::Running, 6));
    assert_eq!(x.logger_gate(0, &mut st), Gate::Wait);
    x.status(&status(SenderId::Logger, 2, ProcessState::Running, k + 1 - LOG_WINDOW));
    assert_eq!(x.logger_gate(0, &mut st), Gate::Go);
    // Real time never waits for the logger.
    let mut r = realtime(5);
    r.begin(k);
    r.status(&status(SenderId::Logger, 1, ProcessState::Running, 0));
    assert_eq!(r.logger_gate(0, &mut st), Gate::Go);
}

#[test]
fn the_real_time_watchdog_holds_the_torque_while_it_counts_then_loses_the_drive() {
    let mut st = StatusSample::default();
    let mut x = realtime(3);
    x.begin(0);
    all_answer(&mut x, 0, &mut st);
    assert!(!x.period_end(&mut st));
    let held = x.end()[1];
    assert_eq!(held, LinkDrive::Torque(1.0));
    // Drive 1 silent: its torque is held for two periods, a miss each ...
    for k in 1..3 {
        x.begin(k);
        x.reference_sample(&reference(k, 1), &mut st);
        for c in [0, 2, 3] {
            x.drive_sample(c, &drive(k, c, 1, 0.0), &mut st);
        }
        assert!(!x.period_end(&mut st));
        assert_eq!(x.end()[1], held, "step {k}");
    }
    assert_eq!(st.deadline_misses, 2);
    // ... an answer resets the count ...
    x.begin(3);
    all_answer(&mut x, 3, &mut st);
    assert!(!x.period_end(&mut st));
    x.end();
    // ... and three silent periods in a row lose it.
    for k in 4..7 {
        x.begin(k);
        x.reference_sample(&reference(k, 1), &mut st);
        let lost = x.period_end(&mut st);
        assert_eq!(lost, k == 6, "step {k}");
        x.end();
    }
    assert_eq!((x.source(1), st.lost_drive_samples[1], st.deadline_misses), (Source::Lost(1), 1, 2 + 4 * 3));
    assert_eq!(x.end()[1], LinkDrive::Unpowered);
}

#[test]
fn a_real_time_period_cut_short_gives_its_answers_the_time_back_up_to_half_a_period() {
    let period = 1_000_000;
    assert_eq!(late_answer_grace(0, 0, period), 0, "a period on time: no grace");
    assert_eq!(late_answer_grace(300_000, 100_000, period), 400_000);
    assert_eq!(late_answer_grace(2_000_000, 0, period), period / 2, "never more than half a period");
    assert_eq!(late_answer_grace(u64::MAX, u64::MAX, period), period / 2);
}
