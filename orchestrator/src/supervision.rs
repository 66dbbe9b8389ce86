//! The restart and reset policy of the pipeline (docs/architecture.md,
//! "Supervision") as a state machine: the supervision loop feeds it what it
//! saw (a process exited, the plant declared one lost, the logger stalled,
//! an external process is gone) and does what it answers (tell the plant,
//! reset, restart, give up, fail the run). No process, no clock: the loop
//! in [`crate::pipeline`] owns those.
//!
//! - A drive, the supervisor or the logger that dies is restarted with the
//!   next incarnation, at most `max_restarts` (sim.toml) times each.
//! - Past that, a drive or the supervisor is given up (its input stays
//!   fail-safe for the rest of the run) and a logger fails the run.
//! - A dead plant fails the run: it is the time master.
//! - A process the plant declared lost while it still runs (silent past the
//!   lock-step deadline or the real-time watchdog), or a stalled logger, is
//!   reset: killed, and then restarted like any process that died.
//! - An external process (`--external`) is never restarted or reset: gone,
//!   it is given up. So is a remote drive cut off by its tunnel.
//! - Once the run is over (the plant finished, or a stop was sent), exits
//!   are the stop, not failures; every process then has a grace period to
//!   exit before it is stopped.

use crate::role::Role;
use savgs_ipc_types::StatusSample;
use std::time::{Duration, Instant};

/// The run's tally of supervision events (summary.json).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Restarts, every process together.
    pub restarts: u64,
    /// Processes given up: fail-safe for the rest of the run.
    pub given_up: u64,
    /// Processes reset (killed while still running, to be restarted).
    pub resets: u64,
}

/// Why a running process is reset.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Silence {
    /// The logger made no progress for a deadline (the plant waited for it
    /// in vain, or in real time it fell behind while the plant ran on).
    Stalled,
    /// The plant declared the drive or supervisor lost: silent past the
    /// deadline or the watchdog.
    DeclaredLost,
}

/// Why a process's exit fails the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    /// The plant is the time master: nothing runs without it.
    TimeMaster,
    /// The logger's restarts are spent: the recording would be incomplete.
    Exhausted,
}

/// What follows a process's exit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Next {
    /// Nothing: it ended with the run, or had ended before.
    Nothing,
    /// Start it again as `incarnation`.
    Restart { incarnation: u32 },
    /// Restarts spent: its input stays fail-safe for the rest of the run.
    GiveUp,
    /// The run fails.
    Fail(Failure),
}

/// The answer to a process's exit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OnExit {
    /// Tell the plant now that this incarnation of the source is lost (a
    /// dead process makes no samples), before anything else.
    pub tell_plant_lost: Option<u32>,
    pub next: Next,
}

/// A reset: kill the running `incarnation`; its exit, fed back as
/// [`Policy::exited`], restarts it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reset {
    pub incarnation: u32,
    pub why: Silence,
}

/// An external role given up: whether the plant is to be told (it died;
/// one the plant declared lost it knows already).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GiveUpExternal {
    pub tell_plant_lost: Option<u32>,
}

#[derive(Debug, Clone)]
struct Member {
    role: Role,
    /// Started by the user (`--external`): never restarted or reset.
    external: bool,
    incarnation: u32,
    restarts: u32,
    /// Given up for the rest of the run.
    gone: bool,
    /// A reset of this incarnation was asked for.
    resetting: bool,
}

/// The restart and reset policy of one case.
#[derive(Debug, Clone)]
pub struct Policy {
    max_restarts: u32,
    members: Vec<Member>,
    over: bool,
    counts: Counts,
}

impl Policy {
    /// `roles`: every role of the case and whether it is external; each
    /// starts as incarnation 1.
    pub fn new(max_restarts: u32, roles: impl IntoIterator<Item = (Role, bool)>) -> Policy {
        let members =
            roles.into_iter().map(|(role, external)| Member { role, external, incarnation: 1, restarts: 0, gone: false, resetting: false }).collect();
        Policy { max_restarts, members, over: false, counts: Counts::default() }
    }

    pub fn counts(&self) -> Counts {
        self.counts
    }

    /// Whether `role` was given up for the rest of the run.
    pub fn is_gone(&self, role: Role) -> bool {
        self.members.iter().any(|m| m.role == role && m.gone)
    }

    /// The incarnation `role` runs as.
    pub fn incarnation(&self, role: Role) -> Option<u32> {
        self.members.iter().find(|m| m.role == role).map(|m| m.incarnation)
    }

    /// The run is over: the plant finished, or a stop was sent. From here
    /// on an exit is the stop, and nothing is reset or given up.
    pub fn over(&mut self) {
        self.over = true;
    }

    /// The process of `role`, started here, exited (`success`: status 0).
    pub fn exited(&mut self, role: Role, success: bool) -> OnExit {
        let (over, max) = (self.over, self.max_restarts);
        let nothing = OnExit { tell_plant_lost: None, next: Next::Nothing };
        let Some(m) = member(&mut self.members, role).filter(|m| !m.external && !m.gone) else { return nothing };
        if success || over {
            return nothing;
        }
        m.resetting = false;
        let tell_plant_lost = role.is_source().then_some(m.incarnation);
        let exhausted = m.restarts >= max;
        let next = if exhausted && role.is_source() {
            m.gone = true;
            self.counts.given_up += 1;
            Next::GiveUp
        } else if role == Role::Plant {
            Next::Fail(Failure::TimeMaster)
        } else if exhausted {
            Next::Fail(Failure::Exhausted)
        } else {
            m.restarts += 1;
            m.incarnation += 1;
            self.counts.restarts += 1;
            Next::Restart { incarnation: m.incarnation }
        };
        OnExit { tell_plant_lost, next }
    }

    /// The plant's status names `incarnation` as the last of `role` it gave
    /// up on, and the process still runs. Resets it when that is the one
    /// running (a lower one was dealt with before).
    pub fn declared_lost(&mut self, role: Role, incarnation: u32) -> Option<Reset> {
        let why = if role == Role::Logger { Silence::Stalled } else { Silence::DeclaredLost };
        self.reset(role, incarnation, why)
    }

    /// The logger's `incarnation` made no progress (seen by [`StallWatch`])
    /// and still runs.
    pub fn logger_stalled(&mut self, incarnation: u32) -> Option<Reset> {
        self.reset(Role::Logger, incarnation, Silence::Stalled)
    }

    fn reset(&mut self, role: Role, incarnation: u32, why: Silence) -> Option<Reset> {
        if self.over || role == Role::Plant {
            return None;
        }
        let m = member(&mut self.members, role).filter(|m| !m.external && !m.gone && !m.resetting && m.incarnation == incarnation)?;
        m.resetting = true;
        self.counts.resets += 1;
        Some(Reset { incarnation, why })
    }

    /// The external process of `role` was seen `dead`, or the plant
    /// declared it lost. Given up once; never restarted or reset.
    pub fn external_gone(&mut self, role: Role, dead: bool) -> Option<GiveUpExternal> {
        if self.over {
            return None;
        }
        let m = member(&mut self.members, role).filter(|m| m.external && !m.gone)?;
        m.gone = true;
        self.counts.given_up += 1;
        Some(GiveUpExternal { tell_plant_lost: dead.then_some(m.incarnation) })
    }

    /// The remote drive of `role` was cut off by its tunnel, declared lost
    /// and stopped: given up, not restarted (a restart would be as cut off).
    pub fn cut_off(&mut self, role: Role) {
        if let Some(m) = member(&mut self.members, role).filter(|m| !m.gone) {
            m.gone = true;
            self.counts.given_up += 1;
        }
    }
}

fn member(members: &mut [Member], role: Role) -> Option<&mut Member> {
    members.iter_mut().find(|m| m.role == role)
}

/// The incarnation of `role` that the plant's status says it last gave up
/// on (0: none): a drive or the supervisor it declared lost, the logger it
/// waited a whole deadline for in vain.
pub fn lost_incarnation(role: Role, plant: &StatusSample) -> u32 {
    match role {
        Role::Supervisor => plant.lost_supervisor_incarnation,
        Role::Logger => plant.logger_stalled_incarnation,
        Role::Drive(c) => plant.lost_drive_incarnation[c as usize],
        Role::Plant => 0,
    }
}

/// Real time: the plant never waits for the logger, so the loop watches
/// it. A logger whose progress has not moved for `deadline` while the
/// plant ran more than `window` steps ahead of it is stalled.
#[derive(Debug, Clone)]
pub struct StallWatch {
    deadline: Duration,
    window: u64,
    /// The logger's last reported step and when it last moved.
    moved: Option<(u64, Instant)>,
}

impl StallWatch {
    pub fn new(deadline: Duration, window: u64) -> StallWatch {
        StallWatch { deadline, window, moved: None }
    }

    /// The last steps the logger and the plant reported (`u64::MAX`: none
    /// yet), as of `now`. True when the logger stalled; the watch then
    /// starts over.
    pub fn observe(&mut self, logger_step: u64, plant_step: u64, now: Instant) -> bool {
        if self.moved.is_none_or(|(s, _)| s != logger_step) {
            self.moved = Some((logger_step, now));
        }
        let (s, since) = self.moved.expect("set above");
        let ahead = plant_step != u64::MAX && (s == u64::MAX || plant_step > s + self.window);
        if ahead && now - since > self.deadline {
            self.moved = None;
            return true;
        }
        false
    }
}

/// Once the run is over (the plant finished, or a stop was sent), every
/// process has `grace` to exit; past that the ones still running are
/// stopped, so that a case never waits for ever.
#[derive(Debug, Clone)]
pub struct Grace {
    grace: Duration,
    /// When the run was first seen over.
    over_since: Option<Instant>,
}

impl Grace {
    pub fn new(grace: Duration) -> Grace {
        Grace { grace, over_since: None }
    }

    /// The run is seen over at `now`: true once the grace is spent.
    pub fn spent(&mut self, now: Instant) -> bool {
        now - *self.over_since.get_or_insert(now) > self.grace
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use savgs_config::Corner;

    const RL: Role = Role::Drive(Corner::RearLeft);

    fn policy(max_restarts: u32) -> Policy {
        Policy::new(max_restarts, Role::roster(true).into_iter().map(|r| (r, false)))
    }

    #[test]
    fn a_dead_drive_is_restarted_with_the_next_incarnation_and_the_plant_told() {
        let mut p = policy(2);
        let e = p.exited(RL, false);
        assert_eq!(e, OnExit { tell_plant_lost: Some(1), next: Next::Restart { incarnation: 2 } });
        assert_eq!(p.incarnation(RL), Some(2));
        let e = p.exited(RL, false);
        assert_eq!(e, OnExit { tell_plant_lost: Some(2), next: Next::Restart { incarnation: 3 } });
        assert_eq!(p.counts(), Counts { restarts: 2, given_up: 0, resets: 0 });
    }

    #[test]
    fn past_max_restarts_a_source_is_given_up_and_the_logger_fails_the_run() {
        let mut p = policy(1);
        assert_eq!(p.exited(Role::Supervisor, false).next, Next::Restart { incarnation: 2 });
        let e = p.exited(Role::Supervisor, false);
        assert_eq!(e, OnExit { tell_plant_lost: Some(2), next: Next::GiveUp });
        // Given up: a later exit (there is none to restart) changes nothing.
        assert_eq!(p.exited(Role::Supervisor, false).next, Next::Nothing);
        assert_eq!(p.exited(Role::Logger, false), OnExit { tell_plant_lost: None, next: Next::Restart { incarnation: 2 } });
        assert_eq!(p.exited(Role::Logger, false), OnExit { tell_plant_lost: None, next: Next::Fail(Failure::Exhausted) });
        assert_eq!(p.counts(), Counts { restarts: 2, given_up: 1, resets: 0 });
    }

    #[test]
    fn with_max_restarts_0_the_first_death_gives_a_drive_up() {
        let mut p = policy(0);
        assert_eq!(p.exited(RL, false), OnExit { tell_plant_lost: Some(1), next: Next::GiveUp });
        assert_eq!(p.incarnation(RL), Some(1));
    }

    #[test]
    fn a_dead_plant_fails_the_run_whatever_the_budget() {
        let mut p = policy(5);
        assert_eq!(p.exited(Role::Plant, false), OnExit { tell_plant_lost: None, next: Next::Fail(Failure::TimeMaster) });
    }

    #[test]
    fn an_exit_with_success_or_after_the_run_is_the_stop() {
        let mut p = policy(1);
        assert_eq!(p.exited(RL, true).next, Next::Nothing);
        p.over();
        assert_eq!(p.exited(Role::Plant, false), OnExit { tell_plant_lost: None, next: Next::Nothing });
        assert_eq!(p.exited(Role::Supervisor, false).next, Next::Nothing);
        assert_eq!(p.declared_lost(RL, 1), None);
        assert_eq!(p.counts(), Counts::default());
    }

    #[test]
    fn a_drive_the_plant_declared_lost_is_reset_once_then_restarted() {
        let mut p = policy(1);
        // An incarnation the plant gave up on before is not the running one.
        assert_eq!(p.declared_lost(RL, 0), None);
        assert_eq!(p.declared_lost(RL, 1), Some(Reset { incarnation: 1, why: Silence::DeclaredLost }));
        // Still killed, not yet reaped: not reset twice.
        assert_eq!(p.declared_lost(RL, 1), None);
        assert_eq!(p.exited(RL, false).next, Next::Restart { incarnation: 2 });
        // The plant's status still names incarnation 1 until 2 answers.
        assert_eq!(p.declared_lost(RL, 1), None);
        assert_eq!(p.declared_lost(RL, 2), Some(Reset { incarnation: 2, why: Silence::DeclaredLost }));
        assert_eq!(p.exited(RL, false).next, Next::GiveUp);
        assert_eq!(p.counts(), Counts { restarts: 1, given_up: 1, resets: 2 });
    }

    #[test]
    fn a_stalled_logger_is_reset_whether_the_plant_or_the_watch_saw_it() {
        let mut p = policy(1);
        assert_eq!(p.declared_lost(Role::Logger, 1), Some(Reset { incarnation: 1, why: Silence::Stalled }));
        assert_eq!(p.logger_stalled(1), None, "one reset per incarnation");
        assert_eq!(p.exited(Role::Logger, false).next, Next::Restart { incarnation: 2 });
        // The watch saw the old incarnation's status.
        assert_eq!(p.logger_stalled(1), None);
        assert_eq!(p.logger_stalled(2), Some(Reset { incarnation: 2, why: Silence::Stalled }));
        assert_eq!(p.counts().resets, 2);
    }

    #[test]
    fn the_plant_is_never_reset() {
        let mut p = policy(1);
        assert_eq!(p.declared_lost(Role::Plant, 1), None);
    }

    #[test]
    fn an_external_role_is_given_up_once_and_never_restarted() {
        let roles = Role::roster(true).into_iter().map(|r| (r, r == Role::Supervisor));
        let mut p = Policy::new(3, roles);
        assert_eq!(p.declared_lost(Role::Supervisor, 1), None);
        assert_eq!(p.exited(Role::Supervisor, false).next, Next::Nothing);
        assert_eq!(p.external_gone(Role::Supervisor, true), Some(GiveUpExternal { tell_plant_lost: Some(1) }));
        assert_eq!(p.external_gone(Role::Supervisor, true), None);
        assert_eq!(p.external_gone(RL, true), None, "not external");
        assert_eq!(p.counts(), Counts { restarts: 0, given_up: 1, resets: 0 });

        let mut p = Policy::new(3, [(RL, true)]);
        assert_eq!(p.external_gone(RL, false), Some(GiveUpExternal { tell_plant_lost: None }), "declared lost: the plant knows");
        let mut p = Policy::new(3, [(RL, true)]);
        p.over();
        assert_eq!(p.external_gone(RL, true), None);
    }

    #[test]
    fn a_drive_cut_off_by_its_tunnel_is_given_up_not_restarted() {
        let mut p = policy(3);
        p.cut_off(RL);
        p.cut_off(RL);
        assert_eq!(p.counts().given_up, 1);
        assert_eq!(p.exited(RL, false).next, Next::Nothing);
        assert_eq!(p.declared_lost(RL, 1), None);
    }

    #[test]
    fn lost_incarnation_reads_the_plant_status_of_the_role() {
        let s = StatusSample {
            lost_drive_incarnation: [0, 0, 3, 0],
            lost_supervisor_incarnation: 2,
            logger_stalled_incarnation: 4,
            ..Default::default()
        };
        assert_eq!(lost_incarnation(RL, &s), 3);
        assert_eq!(lost_incarnation(Role::Drive(Corner::FrontLeft), &s), 0);
        assert_eq!(lost_incarnation(Role::Supervisor, &s), 2);
        assert_eq!(lost_incarnation(Role::Logger, &s), 4);
        assert_eq!(lost_incarnation(Role::Plant, &s), 0);
    }

    #[test]
    fn the_grace_counts_from_when_the_run_was_first_seen_over() {
        let t = Instant::now();
        let s = Duration::from_secs;
        let mut g = Grace::new(s(5));
        assert!(!g.spent(t + s(10)), "first seen over at t + 10 s");
        assert!(!g.spent(t + s(15)));
        assert!(g.spent(t + s(15) + Duration::from_millis(1)));
    }

    #[test]
    fn a_logger_is_stalled_only_when_still_for_the_deadline_and_behind_the_window() {
        let t = Instant::now();
        let ms = Duration::from_millis;
        let mut w = StallWatch::new(ms(100), 10);
        assert!(!w.observe(u64::MAX, u64::MAX, t), "nothing reported yet");
        assert!(!w.observe(5, 100, t));
        // Behind, but not still for the deadline yet.
        assert!(!w.observe(5, 200, t + ms(100)));
        assert!(w.observe(5, 200, t + ms(101)));
        // It starts over.
        assert!(!w.observe(5, 300, t + ms(150)));
        // Moving: never stalled, however far behind.
        let mut w = StallWatch::new(ms(100), 10);
        for k in 0..10u64 {
            assert!(!w.observe(k, 1000, t + ms(90 * k)));
        }
        // Still, but within the window of the plant: the plant waits for it.
        let mut w = StallWatch::new(ms(100), 10);
        assert!(!w.observe(5, 15, t));
        assert!(!w.observe(5, 15, t + ms(500)));
        assert!(w.observe(5, 16, t + ms(501)));
        // A logger that never reported, with the plant running.
        let mut w = StallWatch::new(ms(100), 10);
        assert!(!w.observe(u64::MAX, 3, t));
        assert!(w.observe(u64::MAX, 3, t + ms(101)));
    }
}
