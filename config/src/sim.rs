//! Simulation and process settings: rates, deadlines, fail-safe ramps,
//! logging. File: `sim.toml`.

use crate::{units, ConfigError, Ctx, Validate};
use serde::Deserialize;

/// Where the control processes of a real-time run under a real-time
/// policy (`--sched fifo|rr`) run, when `--pin-cpu` does not say.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RealtimePlacement {
    /// The plant, the drives and the supervisor share one CPU (the last one
    /// the run may use), the logger and everything else run anywhere: a
    /// stall of one CPU then delays the whole control loop together, rather
    /// than the drives on the stalled CPU missing the plant's periods on
    /// the other.
    OneCpu,
    /// Every process where the kernel puts it.
    Spread,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sim {
    /// Rate at which plant, drives and supervisor exchange samples [Hz].
    pub actuator_rate_hz: f64,
    /// Integration steps of the plant inside one actuator period, with the
    /// stiff dissipative terms (brakes in their fade band, the tire's
    /// low-speed contact damping) taken implicitly.
    pub plant_substeps: u32,
    /// Explicit integration steps per period while the car moves through
    /// the low-speed regime (launch, the end of a stop): the fast transients
    /// of the tires and brakes there are resolved rather than damped.
    pub plant_substeps_low_speed: u32,
    /// Periods by which the supervisor's reference lags the plant sample it
    /// was computed from (a vehicle-network delay, explicit in the protocol).
    pub supervisor_delay_steps: u32,
    /// Lock-step: wall-clock time the plant waits for a drive's sample before
    /// that sample counts as lost and the corner goes passive [s].
    #[serde(rename = "lockstep_deadline_ms", deserialize_with = "units::ms")]
    pub lockstep_deadline_s: f64,
    /// Real time: how long a drive's or the supervisor's samples may stop,
    /// counted in periods the plant itself ran (a VM stall does not count),
    /// before it is declared lost: the drive's corner goes unpowered (its
    /// last torque was held until then), the supervisor's references stop
    /// being valid [s].
    #[serde(rename = "realtime_watchdog_ms", deserialize_with = "units::ms")]
    pub realtime_watchdog_s: f64,
    /// Wall-clock time the orchestrator waits for every process to report
    /// ready before step 0 [s].
    #[serde(rename = "startup_timeout_ms", deserialize_with = "units::ms")]
    pub startup_timeout_s: f64,
    /// Rate at which a drive ramps its reference to link rotation 0 when the
    /// supervisor is lost, and from the measured angle to the reference after
    /// a restart [rad/s].
    #[serde(rename = "reference_ramp_deg_per_s", deserialize_with = "units::deg")]
    pub reference_ramp_rad_per_s: f64,
    /// How long a drive holds the last reference when the next is missing
    /// (late in real time, or the supervisor gone) before it counts the
    /// supervisor lost and ramps to rotation 0 [s].
    #[serde(rename = "reference_hold_ms", deserialize_with = "units::ms")]
    pub reference_hold_s: f64,
    /// Where the control processes run under a real-time policy.
    pub realtime_placement: RealtimePlacement,
    /// Rows per logger segment (one Parquet file each).
    pub log_segment_rows: u32,
    /// Restarts of one process per case. A drive or the supervisor that dies
    /// once more is not restarted: its corner stays unpowered (the
    /// references stop) for the rest of the run. The plant is never
    /// restarted, and a logger past its restarts fails the run.
    pub max_restarts: u32,
}

impl Validate for Sim {
    fn validate(&self, ctx: &Ctx) -> Result<(), ConfigError> {
        ctx.range("actuator_rate_hz", self.actuator_rate_hz, 100.0, 20_000.0)?;
        if !(1..=1000).contains(&self.plant_substeps) {
            return Err(ctx.invalid("plant_substeps", self.plant_substeps, "must be in [1, 1000]"));
        }
        if !(1..=1000).contains(&self.plant_substeps_low_speed) {
            return Err(ctx.invalid("plant_substeps_low_speed", self.plant_substeps_low_speed, "must be in [1, 1000]"));
        }
        if self.supervisor_delay_steps > 100 {
            return Err(ctx.invalid("supervisor_delay_steps", self.supervisor_delay_steps, "must be in [0, 100]"));
        }
        ctx.range("lockstep_deadline_ms", self.lockstep_deadline_s * 1e3, 1.0, 60_000.0)?;
        ctx.range("realtime_watchdog_ms", self.realtime_watchdog_s * 1e3, 0.1, 60_000.0)?;
        if self.realtime_watchdog_s * self.actuator_rate_hz < 2.0 - 1e-9 {
            return Err(ctx.invalid(
                "realtime_watchdog_ms",
                crate::num(self.realtime_watchdog_s * 1e3),
                format!(
                    "must be at least two actuator periods ({} ms at actuator_rate_hz = {})",
                    crate::num(2e3 / self.actuator_rate_hz),
                    crate::num(self.actuator_rate_hz)
                ),
            ));
        }
        ctx.range("startup_timeout_ms", self.startup_timeout_s * 1e3, 100.0, 600_000.0)?;
        ctx.positive("reference_ramp_deg_per_s", self.reference_ramp_rad_per_s)?;
        ctx.range("reference_hold_ms", self.reference_hold_s * 1e3, 0.0, 60_000.0)?;
        if !(10..=10_000_000).contains(&self.log_segment_rows) {
            return Err(ctx.invalid("log_segment_rows", self.log_segment_rows, "must be in [10, 10000000]"));
        }
        if self.max_restarts > 100 {
            return Err(ctx.invalid("max_restarts", self.max_restarts, "must be in [0, 100]"));
        }
        Ok(())
    }
}
