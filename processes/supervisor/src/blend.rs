/// Eq. (21a): f = (theta + theta_off)/2 + (theta - theta_off)/pi *
/// atan(a_x,th1 (a_x - a_x,th2)).
///
/// f tends to theta_off for a_x well below a_x,th2 and to the measured link
/// angle theta well above it, so at high acceleration the reference is the
/// link's own angle plus block A's correction: an integrating action that
/// drives the steady pitch error to zero while the link can make the force.
pub fn blend(theta: f64, theta_off: f64, ax: f64, ax_th1: f64, ax_th2: f64) -> f64 {
    (theta + theta_off) / 2.0 + (theta - theta_off) / std::f64::consts::PI * (ax_th1 * (ax - ax_th2)).atan()
}

#[cfg(test)]
mod tests {
    use super::blend;
    use proptest::prelude::*;

    proptest! {
        /// f lies between theta_off and theta, and tends to each end.
        #[test]
        fn between_offset_and_angle(theta in 0.0f64..3.0, off in 0.0f64..3.0, ax in -15.0f64..15.0) {
            let f = blend(theta, off, ax, 3.0, 1.5);
            let (lo, hi) = if theta < off { (theta, off) } else { (off, theta) };
            prop_assert!(f >= lo - 1e-12 && f <= hi + 1e-12);
        }
    }

    #[test]
    fn limits() {
        assert!((blend(1.0, 2.0, -1e9, 3.0, 1.5) - 2.0).abs() < 1e-9);
        assert!((blend(1.0, 2.0, 1e9, 3.0, 1.5) - 1.0).abs() < 1e-9);
        assert!((blend(1.0, 2.0, 1.5, 3.0, 1.5) - 1.5).abs() < 1e-15);
    }
}
