//! The paper's section-V results as numbers, once: report.md sets them
//! beside this tool's values (docs/validation.md lists them), and the
//! paper tests (tests/tests/paper.rs) hold the runs to them.

/// A result as the paper states it: its number and its words.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stated {
    pub value: f64,
    /// The statement as the paper makes it (`more than 700 kJ`).
    pub text: &'static str,
}

/// How far this tool's power figures may be from the paper's: within a
/// factor of 1.5 either way. Not the paper's: the bound this tool sets
/// itself for figures that depend on values the paper does not give (the
/// rotor inertia, the brake's fade band; docs/validation.md).
pub const POWER_FACTOR: f64 = 1.5;

/// Whether `value` is within [`POWER_FACTOR`] of `paper`, either way.
pub fn within_power_factor(value: f64, paper: f64) -> bool {
    value >= paper / POWER_FACTOR && value <= paper * POWER_FACTOR
}

/// Manoeuvre 1: accelerate, cruise, brake to rest (section V-C-1, Figs. 13
/// to 16).
pub mod m1 {
    use super::Stated;

    /// Steady pitch while accelerating, both SAVGS cases [deg].
    pub const ACCEL_PITCH_DEG: Stated = Stated { value: 0.0, text: "zero steady pitch" };
    /// Steady braking pitch, reduction against the passive car [%].
    pub const BRAKE_PITCH_REDUCTION_PCT: Stated = Stated { value: 50.0, text: "more than 50 %" };
    /// Peak pitch in the transients, reduction against the passive car: the
    /// range the paper gives [%].
    pub const TRANSIENT_REDUCTION_PCT: [f64; 2] = [30.0, 80.0];
    /// Electric power peak without the offset (Fig. 15) [W].
    pub const POWER_PEAK_W: Stated = Stated { value: 1200.0, text: "1200 W" };
    /// Electric power peak with the offset (Fig. 15) [W].
    pub const POWER_PEAK_OFFSET_W: Stated = Stated { value: 1970.0, text: "1970 W" };
    /// Mean electric power without the offset (Fig. 15) [W].
    pub const POWER_MEAN_W: Stated = Stated { value: 83.0, text: "83 W" };
    /// Mean electric power with the offset (Fig. 15) [W].
    pub const POWER_MEAN_OFFSET_W: Stated = Stated { value: 142.0, text: "142 W" };
    /// Peak regeneration, both cases (Fig. 15) [W].
    pub const REGEN_PEAK_W: Stated = Stated { value: 1400.0, text: "1.4 kW" };
    /// The highest link speed while generating (Fig. 16, the offset case)
    /// [rad/s].
    pub const GENERATING_LINK_SPEED_RAD_S: Stated = Stated { value: 5.0, text: "~5 rad/s" };
    /// Power to hold the offset, per actuator [W].
    pub const HOLD_OFFSET_W: Stated = Stated { value: 40.0, text: "~40 W per actuator" };
    /// Energy given to the vehicle (Fig. 13) [kJ].
    pub const ENERGY_INPUT_KJ: Stated = Stated { value: 700.0, text: "more than 700 kJ" };
    /// Largest energy imbalance (Fig. 13) [J].
    pub const ENERGY_ERROR_J: Stated = Stated { value: 3.0, text: "less than 3 J" };

    /// The power peak and mean of a SAVGS case, with the offset or not.
    pub fn power(offset: bool) -> (Stated, Stated) {
        if offset {
            (POWER_PEAK_OFFSET_W, POWER_MEAN_OFFSET_W)
        } else {
            (POWER_PEAK_W, POWER_MEAN_W)
        }
    }
}

/// Manoeuvre 2: acceleration and braking ramps of 3 to 10 s (section
/// V-C-2, Fig. 17); the figures are those of the 3 s ramps.
pub mod m2 {
    use super::Stated;

    /// Peak pitch cut against the passive car, without the offset [deg].
    pub const PEAK_PITCH_CUT_DEG: Stated = Stated { value: 0.5, text: "~0.5 deg" };
    /// Peak pitch cut against the passive car, with the offset [deg].
    pub const PEAK_PITCH_CUT_OFFSET_DEG: Stated = Stated { value: 0.75, text: "~0.75 deg" };
    /// Front ground clearance variation, passive [mm].
    pub const CLEARANCE_FRONT_PASSIVE_MM: Stated = Stated { value: 127.0, text: "127 mm" };
    /// Rear ground clearance variation, passive [mm].
    pub const CLEARANCE_REAR_PASSIVE_MM: Stated = Stated { value: 79.0, text: "79 mm" };
    /// Front ground clearance variation, SAVGS with the offset [mm].
    pub const CLEARANCE_FRONT_OFFSET_MM: Stated = Stated { value: 57.0, text: "57 mm" };
    /// Rear ground clearance variation, SAVGS with the offset [mm].
    pub const CLEARANCE_REAR_OFFSET_MM: Stated = Stated { value: 31.0, text: "31 mm" };

    /// The clearance variation's reduction with the offset that the paper's
    /// figures give: front, rear [%].
    pub fn clearance_reduction_pct() -> [f64; 2] {
        let cut = |passive: Stated, offset: Stated| 100.0 * (1.0 - offset.value / passive.value);
        [cut(CLEARANCE_FRONT_PASSIVE_MM, CLEARANCE_FRONT_OFFSET_MM), cut(CLEARANCE_REAR_PASSIVE_MM, CLEARANCE_REAR_OFFSET_MM)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clearance_reductions_are_the_papers_55_and_61_percent() {
        let [front, rear] = m2::clearance_reduction_pct();
        assert_eq!(format!("{front:.0} {rear:.0}"), "55 61");
    }

    #[test]
    fn the_power_factor_bounds_both_ways() {
        assert!(within_power_factor(1800.0, 1200.0) && within_power_factor(800.0, 1200.0));
        assert!(!within_power_factor(1801.0, 1200.0) && !within_power_factor(799.0, 1200.0));
    }
}
