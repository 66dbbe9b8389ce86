//! Why a plant could not be built.

/// Errors of [`crate::Plant::new`].
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    /// A corner's geometry cannot work (for example a link too long for its
    /// strut); names the corner and the configuration key.
    #[error("{corner}: `{key}`: {message}")]
    Geometry { corner: &'static str, key: &'static str, message: String },
    /// Newton's method found no static equilibrium at the start speed.
    #[error("static equilibrium at {speed_mps} m/s: {message}")]
    Equilibrium { speed_mps: f64, message: String },
    /// An invariant of the plant's construction failed (a bug).
    #[error("internal: {0}")]
    Internal(String),
}
