//! Vehicle (plant) parameters: paper Table I plus every choice the paper
//! leaves open. File: `vehicle.toml`.
//!
//! The plant issue extends this module with hardpoints, tires, powertrain,
//! brakes, aero and the driver.

use crate::{units, ConfigError, Ctx, Validate};
use serde::Deserialize;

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
        ctx.range("front_weight_percent", self.front_weight_fraction * 1e2, 1.0, 99.0)
    }
}
