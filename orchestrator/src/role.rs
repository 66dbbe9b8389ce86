//! The roles of a case's processes: which binary runs it, what it sends as,
//! how messages name it.

use savgs_config::Corner;
use savgs_ipc_types::SenderId;

/// One process role of the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The vehicle, time master of the run.
    Plant,
    /// One corner's actuator drive.
    Drive(Corner),
    /// The supervisory pitch controller.
    Supervisor,
    /// Records every sample stream.
    Logger,
}

impl Role {
    /// The processes of a case, in start order: the logger first, so that
    /// it subscribes before any sample exists; the plant, time master, last.
    /// `active`: the case has drives and a supervisor.
    pub fn roster(active: bool) -> Vec<Role> {
        let mut v = vec![Role::Logger];
        if active {
            v.push(Role::Supervisor);
            v.extend(Corner::ALL.map(Role::Drive));
        }
        v.push(Role::Plant);
        v
    }

    /// The binary that runs it (target/release/<bin>).
    pub fn bin(self) -> &'static str {
        match self {
            Role::Plant => "savgs-plant",
            Role::Drive(_) => "savgs-drive",
            Role::Supervisor => "savgs-supervisor",
            Role::Logger => "savgs-logger",
        }
    }

    /// The sender id of its samples.
    pub fn sender(self) -> SenderId {
        match self {
            Role::Plant => SenderId::Plant,
            Role::Drive(c) => SenderId::drive(c as usize).expect("a corner index is 0..4"),
            Role::Supervisor => SenderId::Supervisor,
            Role::Logger => SenderId::Logger,
        }
    }

    /// The role of a sender; None for the orchestrator.
    pub fn of_sender(s: SenderId) -> Option<Role> {
        match s {
            SenderId::Plant => Some(Role::Plant),
            SenderId::Supervisor => Some(Role::Supervisor),
            SenderId::Logger => Some(Role::Logger),
            SenderId::Orchestrator => None,
            d => d.corner_index().map(|i| Role::Drive(Corner::ALL[i])),
        }
    }

    /// `plant`, `drive RL`, ...: names it in messages and its log file.
    pub fn who(self) -> &'static str {
        self.sender().name()
    }

    /// The corner of a drive.
    pub fn corner(self) -> Option<Corner> {
        match self {
            Role::Drive(c) => Some(c),
            _ => None,
        }
    }

    /// A source the plant's exchange waits for (a drive's torque, the
    /// supervisor's references): when it dies the plant is told at once
    /// and runs that input fail-safe.
    pub fn is_source(self) -> bool {
        matches!(self, Role::Drive(_) | Role::Supervisor)
    }

    /// What the plant does without it for the rest of the run, once it is
    /// given up (a source only).
    pub fn fail_safe(self) -> &'static str {
        match self {
            Role::Drive(_) => "its corner stays unpowered",
            _ => "the drives ramp to rotation 0 and hold without references",
        }
    }

    /// What runs without it until its next incarnation is up.
    pub fn meanwhile(self) -> &'static str {
        match self {
            Role::Drive(_) => "its corner runs unpowered meanwhile",
            Role::Supervisor => "the drives ramp towards rotation 0 meanwhile",
            Role::Plant | Role::Logger => "the logger records the lost span as a gap",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roster_starts_the_logger_first_and_the_plant_last() {
        assert_eq!(Role::roster(false), [Role::Logger, Role::Plant]);
        let active = Role::roster(true);
        assert_eq!(active.len(), 7);
        assert_eq!(active[0], Role::Logger);
        assert_eq!(active[1], Role::Supervisor);
        assert_eq!(active[6], Role::Plant);
        assert_eq!(active[2..6], Corner::ALL.map(Role::Drive));
    }

    #[test]
    fn sender_and_role_round_trip() {
        for r in Role::roster(true) {
            assert_eq!(Role::of_sender(r.sender()), Some(r));
        }
        assert_eq!(Role::of_sender(SenderId::Orchestrator), None);
        assert_eq!(Role::Drive(Corner::RearLeft).who(), "drive RL");
        assert_eq!(Role::Drive(Corner::RearLeft).bin(), "savgs-drive");
    }
}
