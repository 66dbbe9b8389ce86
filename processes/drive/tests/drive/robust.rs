//! Arbitrary port inputs, NaN included, never panic the drive nor poison
//! its state: the outputs stay finite and within the limits.

use crate::common::preset;
use proptest::prelude::*;
use savgs_config::maneuver::ActuatorEnvelope;
use savgs_config::Corner;
use savgs_drive::{Drive, DriveInput};

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -50.0..50.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    #[test]
    fn any_input_sequence_keeps_the_drive_finite(
        seq in proptest::collection::vec((value(), -10.0..10.0f64, value(), proptest::option::of(value()), value()), 1..40)
    ) {
        let p = preset();
        let mut drive = Drive::new(&p, Corner::FrontLeft, 0.5).unwrap();
        for (angle, speed, accel, reference, ax) in seq {
            let input = DriveInput {
                link_angle_rad: angle,
                link_speed_rad_s: speed,
                link_accel_rad_s2: accel,
                reference_rad: reference,
                ax_mps2: ax,
                envelope: ActuatorEnvelope::AccelerationBlend,
            };
            let out = drive.step(&input);
            prop_assert!(out.period.link_torque_nm.is_finite() && out.period.dc_power_w.is_finite());
            prop_assert!(out.period.energy.error_j.is_finite());
            prop_assert!(out.period.modulation_max <= 1.0 + 1e-12);
            prop_assert!((0.0..=p.control.theta_max_rad).contains(&out.period.reference_used_rad));
        }
    }
}
