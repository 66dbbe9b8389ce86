//! Unit conversion at the configuration edge. A key that names a unit
//! (`_mm`, `_deg`, `_kmh`, `_n_per_mm`, `_mh`, `_mv_s_per_rad`, `_rpm`, `_g`)
//! is read in that unit and stored in SI by one of these `deserialize_with`
//! helpers.

use serde::{Deserialize, Deserializer};

macro_rules! scaled {
    ($name:ident, $factor:expr, $doc:literal) => {
        #[doc = $doc]
        pub fn $name<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
            Ok(f64::deserialize(d)? * $factor)
        }
    };
}

scaled!(mm, 1e-3, "millimetre -> metre");
scaled!(deg, std::f64::consts::PI / 180.0, "degree -> radian");
scaled!(kmh, 1.0 / 3.6, "km/h -> m/s");
scaled!(n_per_mm, 1e3, "N/mm -> N/m");
scaled!(ns_per_mm, 1e3, "N s/mm -> N s/m");
scaled!(mh, 1e-3, "millihenry -> henry");
scaled!(mv_s_per_rad, 1e-3, "mV s/rad -> V s/rad");
scaled!(rpm, std::f64::consts::PI / 30.0, "rev/min -> rad/s");
scaled!(g, 9.80665, "standard gravity -> m/s^2");
scaled!(percent, 1e-2, "percent -> fraction");
scaled!(kw, 1e3, "kilowatt -> watt");
scaled!(khz, 1e3, "kilohertz -> hertz");
scaled!(ms, 1e-3, "millisecond -> second");
scaled!(kg_cm2, 1e-4, "kg cm^2 -> kg m^2");

/// An `[f64; 3]` point in millimetres -> metres.
pub fn mm3<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let v = <[f64; 3]>::deserialize(d)?;
    Ok([v[0] * 1e-3, v[1] * 1e-3, v[2] * 1e-3])
}
